"""Env benchmark: steps per second of ``MiroSot-v0`` with random actions, against pSim.

``mirosot-sim bench env`` (or ``tools/bench_env.py``) steps ``MiroSot-v0`` with ``wheels``
actions sampled from its action space, ``frame_skip`` 1 at the 60 Hz camera rate, from the
kick-off of a full default-config match (vision, every rule; reset at each goal), for
``--seconds`` simulated seconds per run, the best of ``--runs`` taken in turns (each figure,
``pSim``'s included, once per round, so a drifting machine weighs on all alike):

- against ``idle`` opponents and against the ``default`` team;
- the headline ``steps_per_s`` draws each action from the action space inside the loop, as
  pSim's figure is measured; ``steps_per_s_actions_drawn_ahead`` draws them before the timer;
- the same ticks bare, without the env: the env's own match stepped by ``Match.step`` with the
  commands of the same actions, decoded before the timer, reset where the env resets (the same
  episodes, tick for tick); ``overhead`` is the env's extra time per step over a bare tick, both
  with the actions drawn ahead (the ceiling is 10 %);
- the peer pSim (Box2D, Gymnasium + PettingZoo): its ``VSSSGymEnv``, 3 agent robots with random
  actions against 3 adversaries, 60 Hz, measured here by a Python that has pSim installed
  (``--psim-python PATH``, e.g. a virtual environment's ``bin/python``) or given as a figure
  (``--psim-steps-per-s``). The floors are 1.5x pSim's steps per second with idle opponents and
  1.0x with the default team.
- ``--vector B [B ...]``: the native vector env at those batch sizes instead, with the single
  env and pSim in the same run (:mod:`~mirosot_sim.bench.env_vector`); ``--stages`` then times
  the batch's stages per env-step.
- ``--stages``: ``--runs`` more runs of each (the quickest kept), actions drawn ahead, with
  every stage of the tick timed (:mod:`~mirosot_sim.bench.stages`) and the env's own share
  (``env``: the action's decoding, the observation, the reward and the info, over
  ``Match.step``), in microseconds per step. With pSim's figure it adds the time a step may take
  to meet each floor (``floor_us_per_step``) and what is left of it once the world's stages
  (physics, snapshot, camera, estimator, referee) have run (``floor_left_after_world_us``).

Prints one JSON object. Wall time on purpose: this is not part of a match.
"""

from __future__ import annotations

import argparse
import json
import platform
import subprocess
import time
from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from mirosot_sim.bench.stages import WORLD_STAGES, StageTimers
from mirosot_sim.match.events import EventKind

if TYPE_CHECKING:
    from mirosot_sim.envs.gym_env import MiroSotEnv

FLOOR_VS_PSIM_IDLE = 1.5
FLOOR_VS_PSIM_DEFAULT = 1.0
#: Each opponent's floor, as a multiple of pSim's steps per second.
FLOORS_VS_PSIM = {"idle": FLOOR_VS_PSIM_IDLE, "default": FLOOR_VS_PSIM_DEFAULT}
MAX_OVERHEAD = 0.10
CAMERA_RATE_HZ = 60

#: pSim's side, run by the Python given as --psim-python: prints its steps per second.
PSIM_SCRIPT = """
import contextlib, io, os, sys, tempfile, time, warnings
warnings.filterwarnings("ignore")
os.chdir(tempfile.mkdtemp(prefix="psim-"))  # pSim writes its game config into the cwd
with contextlib.redirect_stdout(io.StringIO()):
    from pSim.vsss_gym_env import VSSSGymEnv
seconds, runs = float(sys.argv[1]), int(sys.argv[2])
best = 0.0
for _ in range(runs):
    with contextlib.redirect_stdout(io.StringIO()):
        env = VSSSGymEnv(num_agent_robots=3, num_adversary_robots=3)
        env.reset(seed=0)
        env.action_space.seed(0)
        n = int(seconds * 60)
        t = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                env.reset()
        best = max(best, n / (time.perf_counter() - t))
print(best)
"""


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="mirosot-sim bench env", description=__doc__)
    p.add_argument("--seconds", type=float, default=30.0, help="simulated s per run (30)")
    p.add_argument("--runs", type=int, default=3, help="runs of each; the best is kept (3)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--psim-python", help="a Python with pSim installed, to measure it here")
    p.add_argument("--psim-steps-per-s", type=float, help="pSim's figure, measured elsewhere")
    p.add_argument("--stages", action="store_true", help="also time each stage of a step")
    p.add_argument(
        "--vector",
        type=_batch_size,
        nargs="+",
        action="extend",
        metavar="B",
        help="measure the vector env at these batch sizes instead (e.g. --vector 1 8 64)",
    )
    return p.parse_args(argv)


def _batch_size(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"a batch size is a whole number >= 1, not {text!r}")
    return value


def prepared(opponent: str, seconds: float, seed: int) -> tuple[MiroSotEnv, list[np.ndarray]]:
    """A reset env against ``opponent`` and the ``wheels`` actions of a run, drawn ahead from its
    action space (seeded with ``seed``)."""
    from mirosot_sim.envs.gym_env import MiroSotEnv

    env = MiroSotEnv(opponent=opponent, action="wheels", frame_skip=1)
    env.reset(seed=seed)
    space = env.action_space
    space.seed(seed)
    return env, [space.sample() for _ in range(round(seconds * CAMERA_RATE_HZ))]


def run_env(
    env: MiroSotEnv,
    actions: list[np.ndarray],
    sample_seed: int | None = None,
    after_reset: Callable[[], None] | None = None,
) -> float:
    """Steps per second of ``env`` stepped with ``actions``, reset at each episode's end (then
    ``after_reset`` is called); ``sample_seed``: draw them in the loop instead, from the action
    space seeded with it (the same actions when it is the seed they were drawn ahead with)."""
    space = env.action_space
    if sample_seed is not None:
        space.seed(sample_seed)
    t0 = time.perf_counter()
    for action in actions:
        if sample_seed is not None:
            action = space.sample()
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
            if after_reset is not None:
                after_reset()
    return len(actions) / (time.perf_counter() - t0)


def run_bare(env: MiroSotEnv, actions: list[np.ndarray]) -> float:
    """Steps per second of the same ticks without the env: its own match, ``Match.step`` with
    the actions' commands (decoded before the timer), reset where the env resets (its next
    match seed): the env's episodes, tick for tick."""
    decode = env.session.codecs[env.team].decode
    commands = [decode(action) for action in actions]
    match = env.session.match
    assert match is not None  # reset made it
    t0 = time.perf_counter()
    for c in commands:
        step = match.step(c)
        if step.done or any(e.kind == EventKind.GOAL for e in step.events):
            env.reset()
    return len(commands) / (time.perf_counter() - t0)


def env_steps_per_s(opponent: str, seconds: float, seed: int, sample: bool = True) -> float:
    """One run of the env: random ``wheels`` actions; ``sample``: drawn from the action space in
    the loop (as pSim's figure is measured), else drawn ahead (the env alone, against the bare
    tick)."""
    env, actions = prepared(opponent, seconds, seed)
    return run_env(env, actions, seed if sample else None)


def bare_steps_per_s(opponent: str, seconds: float, seed: int) -> float:
    """The ticks of :func:`env_steps_per_s` bare (:func:`run_bare`)."""
    return run_bare(*prepared(opponent, seconds, seed))


def env_stages(opponent: str, seconds: float, seed: int) -> dict[str, float]:
    """The run of :func:`env_steps_per_s` with the actions drawn ahead, every stage of the tick
    timed: microseconds per step of each, ``other`` (the rest of ``Match.step``), ``env`` (the
    rest of the env's step, and its resets), ``world`` (the sum of the world's stages) and
    ``total``."""
    env, actions = prepared(opponent, seconds, seed)
    match = env.session.match
    assert match is not None  # reset made it
    timers = StageTimers()
    timers.install(match)
    stepping = StageTimers()  # Match.step as a whole: what the env adds is the rest
    stepping.timed(match, "step", "step")
    n = len(actions)
    wall = n / run_env(env, actions, after_reset=partial(timers.install, match))  # new parts
    step_s = stepping.spent["step"]
    out = timers.per_tick(step_s, n)
    del out["total"]  # Match.step's: the step's total is the env's
    out["env"] = round(1e6 * (wall - step_s) / n, 1)
    out["world"] = round(sum(out[stage] for stage in WORLD_STAGES), 1)
    out["total"] = round(1e6 * wall / n, 1)
    return out


def best_interleaved(runs: int, measures: dict[str, Callable[[], float]]) -> dict[str, float]:
    """The best of ``runs`` of each measure, taken in turns (round by round), so a machine whose
    speed drifts during the benchmark (a shared one) weighs on every figure alike."""
    out = dict.fromkeys(measures, 0.0)
    for _ in range(runs):
        for name, measure in measures.items():
            out[name] = max(out[name], measure())
    return out


def psim_steps_per_s(python: str, seconds: float, runs: int) -> float:
    out = subprocess.run(
        [python, "-c", PSIM_SCRIPT, str(seconds), str(runs)],
        check=True,
        capture_output=True,
        text=True,
    )
    return float(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    out: dict[str, Any] = {"benchmark": "env", "env": "MiroSot-v0", "action": "wheels"}
    out.update(frame_skip=1, camera_rate_hz=CAMERA_RATE_HZ, seconds_per_run=args.seconds)
    out["runs"] = args.runs
    if args.vector:
        from mirosot_sim.bench import env_vector

        out["vector"] = vector = env_vector.main(args)
        if "psim_steps_per_s" in vector:
            out["psim_steps_per_s"] = vector.pop("psim_steps_per_s")
        out["python"] = platform.python_version()
        print(json.dumps(out))
        return 0
    psim = args.psim_steps_per_s
    measures: dict[str, Callable[[], float]] = {}
    for opponent in FLOORS_VS_PSIM:
        measures[f"{opponent}:env"] = partial(env_steps_per_s, opponent, args.seconds, args.seed)
        measures[f"{opponent}:alone"] = partial(
            env_steps_per_s, opponent, args.seconds, args.seed, False
        )
        measures[f"{opponent}:bare"] = partial(bare_steps_per_s, opponent, args.seconds, args.seed)
    if psim is None and args.psim_python:  # pSim's runs in turn with ours
        measures["psim"] = partial(psim_steps_per_s, args.psim_python, args.seconds, 1)
    measured = best_interleaved(args.runs, measures)
    psim = measured.get("psim", psim)
    for opponent in FLOORS_VS_PSIM:
        env_sps, alone = measured[f"{opponent}:env"], measured[f"{opponent}:alone"]
        bare = measured[f"{opponent}:bare"]
        overhead = bare / alone - 1.0  # the env's extra time per step over a bare tick
        out[opponent] = {
            "steps_per_s": round(env_sps, 1),
            "real_time_factor": round(env_sps / CAMERA_RATE_HZ, 2),
            "steps_per_s_actions_drawn_ahead": round(alone, 1),
            "bare_tick_steps_per_s": round(bare, 1),
            "overhead": round(overhead, 4),
            "meets_overhead_ceiling": overhead <= MAX_OVERHEAD,
        }
    if psim is not None:
        out["psim_steps_per_s"] = round(psim, 1)
        for opponent, floor in FLOORS_VS_PSIM.items():
            ratio = out[opponent]["steps_per_s"] / psim
            out[opponent]["vs_psim"] = round(ratio, 3)
            out[opponent]["floor_vs_psim"] = floor
            out[opponent]["meets_floor"] = ratio >= floor
    if args.stages:
        for opponent, floor in FLOORS_VS_PSIM.items():
            figures = out[opponent]
            runs = [env_stages(opponent, args.seconds, args.seed) for _ in range(args.runs)]
            stages = min(runs, key=lambda r: r["total"])  # the quickest run, as for the others
            figures["stages_us_per_step"] = stages
            if psim is not None:  # the floor's time per step, and what the world leaves of it
                budget = 1e6 / (floor * psim)
                figures["floor_us_per_step"] = round(budget, 1)
                figures["floor_left_after_world_us"] = round(budget - stages["world"], 1)
    out["python"] = platform.python_version()
    print(json.dumps(out))
    return 0
