"""Match benchmark: a full default 3v3 match (two 5-minute halves) played headless.

Prints one JSON object: simulated and wall seconds, the real-time factor and the match's own
figures. ``--stages`` plays the match a second time with every stage of the tick timed (vision,
decision, pilots, drive, physics, snapshot, referee, observers) and adds the microseconds per
tick of each: the timers cost a little, so the headline figure is always the untimed run.
The floor: a full match at >= 50x real time on one core. ``--strikers`` also plays the
default team against the naive ``strikers`` team (``scenarios/vs_strikers.yaml``, same seed and
duration) in the same run and reports its real-time factor and its ratio to the first match's:
a team of the project's own commands must not cost much more than the default team (floor:
``STRIKERS_FLOOR_RATIO``).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mirosot_sim.bench.stages import StageTimers

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match

FLOOR_REAL_TIME_FACTOR = 50.0
STRIKERS_FLOOR_RATIO = 0.8
SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"
STRIKERS = SCENARIO.with_name("vs_strikers.yaml")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench match", description=__doc__)
    parser.add_argument("--scenario", default=str(SCENARIO))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--duration", type=float, default=None, help="simulated s (default: full)")
    parser.add_argument("--stages", action="store_true", help="also time each stage of the tick")
    parser.add_argument(
        "--strikers", action="store_true", help="also play default vs strikers, same run"
    )
    args = parser.parse_args(argv)

    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    match = Match(scenario, seed=args.seed, duration_s=args.duration)
    t0 = time.perf_counter()
    result = match.run()
    wall = time.perf_counter() - t0
    out: dict[str, Any] = {
        "benchmark": "match",
        "scenario": result.scenario,
        "seed": result.seed,
        "sim_time_s": round(result.sim_time_s, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(result.sim_time_s / wall, 2),
        "ms_per_camera_tick": round(1e3 * wall / max(result.metrics["ticks"], 1), 4),
        "score": result.score,
        "goals": sum(1 for e in result.events if e["kind"] == "goal"),
        "events": len(result.events),
        "metrics": result.metrics,
        "floor_real_time_factor": FLOOR_REAL_TIME_FACTOR,
        "meets_floor": result.sim_time_s / wall >= FLOOR_REAL_TIME_FACTOR,
        "python": platform.python_version(),
    }
    if args.strikers:
        versus = Match(load_scenario(STRIKERS), seed=args.seed, duration_s=result.sim_time_s)
        t0 = time.perf_counter()
        versus_result = versus.run()
        versus_rtf = versus_result.sim_time_s / (time.perf_counter() - t0)
        ratio = versus_rtf / (result.sim_time_s / wall)
        out["strikers"] = {
            "real_time_factor": round(versus_rtf, 2),
            "ratio_to_first": round(ratio, 3),
            "score": versus_result.score,
            "floor_ratio": STRIKERS_FLOOR_RATIO,
            "meets_floor": ratio >= STRIKERS_FLOOR_RATIO,
        }
    if args.stages:
        timed_match = Match(scenario, seed=args.seed, duration_s=args.duration)
        out["stages_us_per_tick"] = stages(timed_match)
    print(json.dumps(out))
    return 0


def stages(match: Match) -> dict[str, float]:
    """Play ``match`` with each stage of ``Match.tick`` timed: microseconds per camera tick
    (``other``: the loop itself and whatever no stage covers)."""
    timers = StageTimers()
    timers.install(match)
    t0 = time.perf_counter()
    result = match.run()
    return timers.per_tick(time.perf_counter() - t0, result.metrics["ticks"])
