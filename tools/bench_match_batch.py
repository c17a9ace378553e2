"""What stepping matches as a batch costs beyond the matches themselves (``MatchBatch``).

    python tools/bench_match_batch.py [--size 64] [--ticks 200] [--scenario F] [--repeat 3]

Prints one JSON object:

- ``bookkeeping_us_per_slot_tick``: the batch's own work per slot and camera tick at ``--size``
  (the loops over slots, the checks and masks, the orders given, each slot's ``Step``), timed
  with every slot's stage work (script, decision, pilots, drive, referee, views, observers)
  and the batched calls (physics, snapshots, camera, estimator) replaced by constant stubs, so
  that only the bookkeeping is left (``stubs_us_per_slot_tick``: what calling the stubs alone
  costs, and ``bookkeeping_less_stubs_us_per_slot_tick`` the difference);
  ``bookkeeping_us_per_tick_single``: the stubbed step of a single ``Match`` (its batch of one);
- ``batch_us_per_slot_tick`` and ``singles_us_per_slot_tick``: the real matches (idle teams by
  default), stepped as one batch of ``--size`` and as ``--size`` single ``Match`` objects one
  after the other, the fastest of ``--repeat`` rounds.

It reaches into the match's private phases on purpose (the stubs): a benchmark of the
bookkeeping around them. Wall time: take it on a quiet machine (``load_average_1min``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

from mirosot_sim.match.batch import MatchBatch
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import Scenario, load_scenario
from mirosot_sim.testing import situation


def idle_scenario() -> Scenario:
    """Both teams idle from the kick-off formation, every rule on (an env's opponents)."""
    robots = {
        "home1": (-0.6, 0.0, 0.0),
        "home2": (-0.3, 0.3, 0.0),
        "home3": (-0.3, -0.3, 0.0),
        "away1": (0.6, 0.0, 180.0),
        "away2": (0.3, 0.3, 180.0),
        "away3": (0.3, -0.3, 180.0),
    }
    return situation(robots, home="idle", away="idle", duration_s=3600.0, name="idle_3v3")


def stub(batch: MatchBatch) -> None:
    """Replace each slot's stage work and the batched calls by constants: what is left of a
    ``step`` is the batch's bookkeeping."""
    size = batch.size
    snaps = [m.snapshot for m in batch.matches]
    dets = [m.detections for m in batch.matches]
    ests = [m.estimate for m in batch.matches]
    zeros = [0] * size
    batch.worlds.step_tick = lambda active=None: zeros  # type: ignore[method-assign]
    batch.worlds.snapshots = lambda active=None: list(snaps)  # type: ignore[method-assign]
    batch.cameras.observe = lambda s, active=None: dets  # type: ignore[method-assign]
    batch.estimators.update = lambda d, active=None: ests  # type: ignore[method-assign]
    wheels = ([0.0] * len(batch.scenario.robot_ids),) * 2
    for m in batch.matches:
        commands: dict[str, Any] = {}
        m.timeline.due = lambda t_s: ()  # type: ignore[method-assign]
        m._decide = lambda c=commands: c  # type: ignore[method-assign]
        m._wheel_targets = lambda c, w=wheels: w  # type: ignore[method-assign]
        m._judge = lambda snap, side: snap  # type: ignore[method-assign]
        m._saw = lambda det, est: None  # type: ignore[method-assign]
        m._observed = lambda snap: None  # type: ignore[method-assign]
        m.world.set_wheel_target_lists = lambda left, right: None  # type: ignore[method-assign]


def bookkeeping_us(scenario: Scenario, size: int, ticks: int, repeat: int) -> float:
    """Microseconds per slot and tick of a stubbed batch's ``step`` (fastest of ``repeat``)."""
    batch = MatchBatch(scenario, size, seeds=list(range(size)))
    stub(batch)
    commands = [None] * size
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(ticks):
            batch.step(commands)
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / (ticks * size)


def stubs_us(scenario: Scenario, size: int, ticks: int, repeat: int) -> float:
    """Microseconds per slot and tick of calling the stubs alone, as a stubbed step calls them
    (what :func:`bookkeeping_us` includes that is not the batch's)."""
    batch = MatchBatch(scenario, size, seeds=list(range(size)))
    stub(batch)
    matches, worlds = batch.matches, batch.worlds
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(ticks):
            worlds.step_tick(None)
            snaps = worlds.snapshots(None)
            batch.cameras.observe(snaps, None)
            batch.estimators.update(snaps, None)  # type: ignore[arg-type]
            for m in matches:
                m.timeline.due(0.0)
                left, right = m._wheel_targets(m._decide())
                m.world.set_wheel_target_lists(left, right)
                m._judge(m.snapshot, 0)
                m._saw(m.detections, m.estimate)
                m._observed(m.snapshot)
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / (ticks * size)


def single_bookkeeping_us(scenario: Scenario, ticks: int, repeat: int) -> float:
    """The same for one ``Match.step`` (a batch of one)."""
    match = Match(scenario, seed=0)
    stub(match._batch)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(ticks):
            match.step()
        best = min(best, time.perf_counter() - t0)
    return 1e6 * best / ticks


def played_us(scenario: Scenario, size: int, ticks: int, repeat: int) -> tuple[float, float]:
    """Microseconds per slot and tick of the real matches: as a batch, as single matches."""
    best_batch = best_singles = float("inf")
    for _ in range(repeat):
        batch = MatchBatch(scenario, size, seeds=list(range(size)))
        commands = [None] * size
        t0 = time.perf_counter()
        for _ in range(ticks):
            batch.step(commands)
        best_batch = min(best_batch, time.perf_counter() - t0)
        singles = [Match(scenario, seed=b) for b in range(size)]
        t0 = time.perf_counter()
        for _ in range(ticks):
            for match in singles:
                match.step()
        best_singles = min(best_singles, time.perf_counter() - t0)
    per = 1e6 / (ticks * size)
    return best_batch * per, best_singles * per


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench_match_batch", description=__doc__)
    parser.add_argument("--size", type=int, default=64, help="slots in the batch")
    parser.add_argument("--ticks", type=int, default=200, help="camera ticks per round")
    parser.add_argument("--scenario", type=Path, help="a scenario file (default: idle 3v3)")
    parser.add_argument("--repeat", type=int, default=3, help="rounds; the fastest is kept")
    args = parser.parse_args(argv)
    scenario = load_scenario(args.scenario) if args.scenario else idle_scenario()
    load = os.getloadavg()[0]
    keeping = bookkeeping_us(scenario, args.size, args.ticks * 5, args.repeat)
    stubs = stubs_us(scenario, args.size, args.ticks * 5, args.repeat)
    keeping_one = single_bookkeeping_us(scenario, args.ticks * 50, args.repeat)
    batch_us, singles_us = played_us(scenario, args.size, args.ticks, args.repeat)
    out = {
        "benchmark": "match_batch",
        "scenario": scenario.name,
        "size": args.size,
        "ticks": args.ticks,
        "bookkeeping_us_per_slot_tick": round(keeping, 3),
        "stubs_us_per_slot_tick": round(stubs, 3),
        "bookkeeping_less_stubs_us_per_slot_tick": round(keeping - stubs, 3),
        "bookkeeping_us_per_tick_single": round(keeping_one, 3),
        "batch_us_per_slot_tick": round(batch_us, 1),
        "singles_us_per_slot_tick": round(singles_us, 1),
        "load_average_1min": round(load, 2),
        "python": sys.version.split()[0],
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
