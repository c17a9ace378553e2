"""Options and arguments checked where they enter: ``serve``'s numbers, the envs' options and
actions, the stepping API's seeds, durations and commands. A bad one is refused naming the
option or argument (exit 2 on the command line; ValueError or TypeError in Python), before
anything changes; the right kind of value in another type (a numpy integer, a numpy bool) is
taken. The cases are tables: every option against every kind of wrong value.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from mirosot_sim.cli import main
from mirosot_sim.match.loop import Match
from mirosot_sim.strategy.commands import WheelSpeeds
from mirosot_sim.testing import situation

# --- serve's numbers ---------------------------------------------------------------------------
SERVE_NUMBERS = {
    "--speed": ["1e-300", "0", "-1", "nan", "inf", "1e9", "fast", "0.0009"],
    "--give-up-s": ["0", "-1", "nan", "inf", "x"],
    "--idle-step-s": ["0", "-2", "nan"],
    "--transition-s": ["-1", "nan", "inf"],
    "--commands": ["0", "65536", "1.5", "x"],
    "--placement": ["-1", "70000"],
    "--seed": ["-1", "1.5"],
    "--duration": ["0", "-1", "nan"],
}


@pytest.mark.parametrize(
    ("option", "value"), [(o, v) for o, vs in SERVE_NUMBERS.items() for v in vs]
)
def test_serve_refuses_a_bad_number_naming_the_option(
    capsys: pytest.CaptureFixture[str], option: str, value: str
) -> None:
    with pytest.raises(SystemExit) as stop:
        main(["serve", "any.yaml", f"{option}={value}"])
    err = capsys.readouterr().err
    assert stop.value.code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and option in lines[0] and "Traceback" not in err, err


@pytest.mark.parametrize("value", ["0.001", "1000"])
def test_serve_takes_the_ends_of_its_speed_range(value: str) -> None:
    from mirosot_sim.cli import build_parser

    args = build_parser().parse_args(["serve", "any.yaml", "--speed", value])
    assert args.speed == float(value)


# --- the envs' options -------------------------------------------------------------------------
BAD_OPTIONS: dict[str, list[Any]] = {
    "reward": ["goal", ["goal"], 1.0, {"goal": "1"}, {"goal": math.nan}, {"goal": True},
               {"style": 1.0}],
    "frame_skip": [0, -1, 1.5, True, "2", np.float64(2.0), None],
    "end_on_goal": ["no", 1, None, 0.0, "False"],
    "max_episode_s": [True, 0, -1.0, math.nan, math.inf, "5", 1j],
    "render_width_px": [-1, 0, 10, 10**9, 640.0, True, "640"],
    "observation": ["oracle", None],
    "action": ["torque"],
    "opponent": ["no_such_strategy"],
}  # fmt: skip
GOOD_OPTIONS: dict[str, list[Any]] = {
    "frame_skip": [np.int64(2), np.uint8(3)],
    "end_on_goal": [np.bool_(False)],
    "max_episode_s": [np.float32(2.5), 3],
    "render_width_px": [np.int32(320)],
    "reward": [{"goal": np.float32(2.0), "ball_approach": 1}],
}


def _make(kind: str, **options: Any) -> Any:
    if kind == "gym":
        from mirosot_sim.envs import MiroSotEnv

        return MiroSotEnv(**options)
    from mirosot_sim.envs.parallel import parallel_env

    return parallel_env(**options)


@pytest.mark.parametrize("kind", ["gym", "pettingzoo"])
@pytest.mark.parametrize(
    ("option", "value"), [(o, v) for o, vs in BAD_OPTIONS.items() for v in vs], ids=repr
)
def test_an_env_refuses_a_bad_option_naming_it(kind: str, option: str, value: Any) -> None:
    with pytest.raises(ValueError) as refused:
        _make(kind, **{option: value})
    assert option.split("_px")[0].split("_s")[0] in str(refused.value) or (
        option == "opponent" and "no_such_strategy" in str(refused.value)
    ), str(refused.value)


@pytest.mark.parametrize("kind", ["gym", "pettingzoo"])
@pytest.mark.parametrize(
    ("option", "value"), [(o, v) for o, vs in GOOD_OPTIONS.items() for v in vs], ids=repr
)
def test_an_env_takes_numpy_numbers_and_bools(kind: str, option: str, value: Any) -> None:
    env = _make(kind, **{option: value})
    opts = env.session.opts
    if option == "frame_skip":
        assert opts.frame_skip == int(value) and type(opts.frame_skip) is int
    if option == "end_on_goal":
        assert opts.end_on_goal is bool(value)
    if option == "max_episode_s":
        assert opts.max_episode_s == pytest.approx(float(value))


BAD_ACTIONS = [  # six entries: the wheels of three robots
    np.full(6, 0.5 + 0.5j),
    np.full(6, "0.5"),
    np.array([0.5] * 5 + [None], dtype=object),
    [0.5] * 5 + ["x"],
]


@pytest.mark.parametrize("action", BAD_ACTIONS, ids=repr)
def test_an_action_that_is_not_real_numbers_is_refused_and_the_episode_goes_on(
    action: Any,
) -> None:
    env = _make("gym", max_episode_s=1.0)
    env.reset(seed=1)
    with pytest.raises(ValueError, match="must be real numbers"):
        env.step(action)
    obs, *_ = env.step(np.full(6, 0.5, np.float32))  # the refused one stepped nothing
    assert env.session.match.snapshot.t_s == pytest.approx(1 / 60)
    assert obs.shape == env.observation_space.shape


# --- the stepping API --------------------------------------------------------------------------
def _scenario() -> Any:
    return situation({"home1": (-0.3, 0.0, 0.0)}, ball=(0.0, 0.0), away="idle", duration_s=0.5)


BAD_SEEDS = [-1, -(2**40), 1.5, "1", True, np.float64(1.0), [1]]
BAD_DURATIONS = [math.nan, -1.0, 0, math.inf, True, "3", 1j]
BAD_COMMANDS = [["home1"], ("home1", WheelSpeeds(1, 1)), "home1", 3, {"home1"}]


@pytest.mark.parametrize("seed", BAD_SEEDS, ids=repr)
def test_a_bad_seed_is_refused_naming_it_and_a_refused_reset_keeps_the_old_one(seed: Any) -> None:
    with pytest.raises((ValueError, TypeError), match="seed"):
        Match(_scenario(), seed=seed, external_teams=("home",))
    match = Match(_scenario(), seed=7, external_teams=("home",))
    match.step({"home1": WheelSpeeds(0.5, 0.4)})
    with pytest.raises((ValueError, TypeError), match="seed"):
        match.reset(seed)
    assert match.seed == 7
    match.reset()  # the seed it had: the same start as a new match with it
    fresh = Match(_scenario(), seed=7, external_teams=("home",))
    for m in (match, fresh):
        m.step({"home1": WheelSpeeds(0.5, 0.4)})
    assert match.result().digest == fresh.result().digest


@pytest.mark.parametrize("duration", BAD_DURATIONS, ids=repr)
def test_a_bad_duration_is_refused_naming_it(duration: Any) -> None:
    with pytest.raises((ValueError, TypeError), match="duration_s"):
        Match(_scenario(), duration_s=duration)


def test_numpy_whole_seeds_and_real_durations_are_taken() -> None:
    a = Match(_scenario(), seed=np.int64(3), duration_s=np.float32(0.25))
    b = Match(_scenario(), seed=3, duration_s=0.25)
    assert type(a.seed) is int and a.run().digest == b.run().digest


@pytest.mark.parametrize("commands", BAD_COMMANDS, ids=repr)
def test_commands_that_are_not_a_mapping_are_a_type_error_and_nothing_is_stepped(
    commands: Any,
) -> None:
    match = Match(_scenario(), seed=1, external_teams=("home",))
    with pytest.raises(TypeError, match="commands must be a mapping"):
        match.step(commands)
    assert match.snapshot.t_s == 0.0 and not match.done
    match.step(None)
    assert match.snapshot.t_s == pytest.approx(1 / 60)


def test_the_pettingzoo_env_refuses_a_negative_seed_and_keeps_its_generator() -> None:
    env = _make("pettingzoo")
    env.reset(seed=4)
    state = env._rng.bit_generator.state
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)
    assert env._rng.bit_generator.state == state
