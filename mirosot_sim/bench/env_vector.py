"""``bench env --vector B [B ...]``: steps per second of the native vector env
(:class:`~mirosot_sim.envs.vector.MiroSotVectorEnv`) at each batch size B, against the single
``MiroSot-v0`` and pSim measured in the same run.

Each figure is the sum over the batch: env-steps (one sub-env's step) per second of wall time,
in one process, with random ``wheels`` actions drawn from the batched action space inside the
loop (as pSim's and the single env's figures are measured), ``frame_skip`` 1 from the kick-off
of a full default-config match, ``--seconds`` simulated seconds per match and run, the best of
``--runs`` taken in turns. Against ``idle`` opponents and the ``default`` team. Floors, at
B = :data:`FLOOR_BATCH`: 3x pSim idle, 1.0x pSim default; at B = 1: no slower than the single
env of the same run. ``pymunk`` is the ceiling the issue names: pymunk's own ``Space.step`` of
the match's space timed alone (us per substep), and the env-steps per second that the physics
substeps alone would allow (``ceiling_steps_per_s``).

With ``--stages``, one more run at each B with ``MatchBatch.add_stage_hook`` timing every stage
of the batch tick, in microseconds per env-step (the stage's time for the whole batch over B),
``env`` the vector env's own share (decoding, observation, reward, info, autoresets: what is not
``MatchBatch.step``) and ``total``: what does not shrink with B shows there.

Prints one JSON object (under ``vector``). Wall time on purpose: this is not part of a match.
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING, Any

from mirosot_sim.bench.stages import StageTimers

if TYPE_CHECKING:
    from mirosot_sim.envs.vector import MiroSotVectorEnv

CAMERA_RATE_HZ = 60
#: The batch size the floors are set at, and the floors (multiples of pSim's steps per second).
FLOOR_BATCH = 64
FLOORS_VS_PSIM = {"idle": 3.0, "default": 1.0}
OPPONENTS = ("idle", "default")


class HookTimer:
    """A ``MatchBatch`` stage hook: seconds in each stage, from one stage's start to the next's
    (``end`` closes the last)."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = {}
        self._stage: str | None = None
        self._t0 = 0.0

    def __call__(self, stage: str) -> None:
        now = time.perf_counter()
        if self._stage is not None:
            self.spent[self._stage] = self.spent.get(self._stage, 0.0) + now - self._t0
        self._stage = None if stage == "end" else stage
        self._t0 = now


def prepared(opponent: str, size: int, seed: int) -> MiroSotVectorEnv:
    """A reset vector env of ``size`` matches against ``opponent``, its action space seeded."""
    from mirosot_sim.envs.vector import MiroSotVectorEnv

    env = MiroSotVectorEnv(size, opponent=opponent, action="wheels", frame_skip=1)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    return env


def run_vector(env: MiroSotVectorEnv, ticks: int) -> float:
    """Env-steps per second of ``ticks`` steps of ``env`` (each ``num_envs`` env-steps)."""
    space = env.action_space
    t0 = time.perf_counter()
    for _ in range(ticks):
        env.step(space.sample())
    return ticks * env.num_envs / (time.perf_counter() - t0)


def vector_steps_per_s(opponent: str, size: int, seconds: float, seed: int) -> float:
    return run_vector(prepared(opponent, size, seed), round(seconds * CAMERA_RATE_HZ))


def vector_stages(opponent: str, size: int, seconds: float, seed: int) -> dict[str, float]:
    """The run of :func:`vector_steps_per_s` with every stage of the batch tick timed:
    microseconds per env-step of each, ``other`` (the rest of ``MatchBatch.step``), ``env``
    (the rest of the env's step) and ``total``."""
    env = prepared(opponent, size, seed)
    batch = env.batch
    assert batch is not None  # reset made it
    hook = HookTimer()
    batch.add_stage_hook(hook)
    stepping = StageTimers()
    stepping.timed(batch, "step", "step")
    ticks = round(seconds * CAMERA_RATE_HZ)
    wall = ticks * size / run_vector(env, ticks)
    n = ticks * size
    out = {k: round(1e6 * v / n, 2) for k, v in sorted(hook.spent.items(), key=lambda kv: -kv[1])}
    step_s = stepping.spent["step"]
    out["other"] = round(1e6 * (step_s - sum(hook.spent.values())) / n, 2)
    out["env"] = round(1e6 * (wall - step_s) / n, 2)
    out["total"] = round(1e6 * wall / n, 2)
    return out


def pymunk_substep_us(seed: int, substeps: int = 2000) -> tuple[float, int]:
    """pymunk's own ``Space.step`` of a default kick-off match's space (3v3), timed alone after
    a second of play: microseconds per substep, and the substeps per camera tick."""
    from mirosot_sim.envs.session import kickoff_scenario
    from mirosot_sim.match.loop import Match

    match = Match(kickoff_scenario(), seed=seed)
    for _ in range(CAMERA_RATE_HZ):
        match.step()
    physics = match.config.physics
    space, dt = match.world.space, physics.physics_dt_s
    t0 = time.perf_counter()
    for _ in range(substeps):
        space.step(dt)
    return 1e6 * (time.perf_counter() - t0) / substeps, physics.substeps


def main(args: argparse.Namespace) -> dict[str, Any]:
    """The ``vector`` part of ``bench env``'s JSON (the caller adds pSim's and prints)."""
    from mirosot_sim.bench import env as bench_env

    sizes = sorted(set(args.vector))
    if any(b < 1 for b in sizes):
        raise ValueError(f"--vector: batch sizes must be >= 1, got {args.vector}")
    load_before = os.getloadavg()[0]
    measures: dict[str, Callable[[], float]] = {}
    for opponent in OPPONENTS:
        measures[f"{opponent}:single"] = partial(
            bench_env.env_steps_per_s, opponent, args.seconds, args.seed
        )
        for b in sizes:
            measures[f"{opponent}:{b}"] = partial(
                vector_steps_per_s, opponent, b, args.seconds, args.seed
            )
    if args.psim_steps_per_s is None and args.psim_python:
        measures["psim"] = partial(bench_env.psim_steps_per_s, args.psim_python, args.seconds, 1)
    measured = bench_env.best_interleaved(args.runs, measures)
    psim = measured.get("psim", args.psim_steps_per_s)
    substep_us, substeps = pymunk_substep_us(args.seed)
    ceiling = 1e6 / (substep_us * substeps)
    out: dict[str, Any] = {"sizes": sizes, "floor_batch": FLOOR_BATCH}
    out["pymunk"] = {
        "space_step_us_per_substep": round(substep_us, 2),
        "substeps_per_step": substeps,
        "ceiling_steps_per_s": round(ceiling, 1),
    }
    for opponent in OPPONENTS:
        single = measured[f"{opponent}:single"]
        figures: dict[str, Any] = {"single_env_steps_per_s": round(single, 1)}
        for b in sizes:
            sps = measured[f"{opponent}:{b}"]
            row: dict[str, Any] = {
                "steps_per_s": round(sps, 1),
                "vs_single_env": round(sps / single, 3),
                "vs_ceiling": round(sps / ceiling, 3),
            }
            if psim is not None:
                row["vs_psim"] = round(sps / psim, 3)
            if b == 1:
                row["meets_single_env_floor"] = sps >= single
            if b == FLOOR_BATCH and psim is not None:
                row["floor_vs_psim"] = FLOORS_VS_PSIM[opponent]
                row["meets_floor"] = sps / psim >= FLOORS_VS_PSIM[opponent]
            if args.stages:
                runs = [
                    vector_stages(opponent, b, args.seconds, args.seed) for _ in range(args.runs)
                ]
                row["stages_us_per_env_step"] = min(runs, key=lambda r: r["total"])
            figures[str(b)] = row
        out[opponent] = figures
    if psim is not None:
        out["psim_steps_per_s"] = round(psim, 1)
    out["load_1min"] = [round(load_before, 2), round(os.getloadavg()[0], 2)]  # before, after
    return out
