"""An env can be copied: ``pickle`` and ``copy.deepcopy`` of the Gymnasium env (bare and as
``gymnasium.make`` wraps it), the PettingZoo parallel env and its AEC form give an env in the same
state, which then goes on exactly as the original does with the same actions, and is
independent of it. Before the first reset, in the middle of an episode and after its end; every
action level; a scenario file or a Scenario object.
"""

from __future__ import annotations

import copy
import pickle
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from mirosot_sim.envs import MiroSotEnv
from mirosot_sim.envs.parallel import env as aec_env
from mirosot_sim.envs.parallel import parallel_env
from mirosot_sim.testing import situation

ROOT = Path(__file__).resolve().parents[2]
COPIES: dict[str, Callable[[Any], Any]] = {
    "pickle": lambda e: pickle.loads(pickle.dumps(e)),
    "deepcopy": copy.deepcopy,
}


def _actions(space: Any, n: int, seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1, 1, space.shape).astype(np.float32) for _ in range(n)]


def _same(a: Any, b: Any) -> None:
    """Two step (or reset) results are equal, arrays to the bit."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, tuple | list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert np.array_equal(a, b)
    else:
        assert a == b


@pytest.mark.parametrize("how", COPIES)
@pytest.mark.parametrize("action", ["wheels", "velocity", "command"])
@pytest.mark.parametrize("steps", [None, 0, 17])  # None: copied before any reset
def test_a_gym_env_copy_goes_on_as_the_original(how: str, action: str, steps: int | None) -> None:
    env = MiroSotEnv(action=action, frame_skip=2, max_episode_s=1.0)
    acts = _actions(env.action_space, 40, 5)
    if steps is not None:
        env.reset(seed=3)
        for a in acts[:steps]:
            env.step(a)
    twin = COPIES[how](env)
    if steps is None:
        _same(env.reset(seed=3), twin.reset(seed=3))
    for a in acts[steps or 0 : (steps or 0) + 12]:
        _same(env.step(a), twin.step(a))
    _same(env.reset(), twin.reset())  # the generators were copied too: the same next seed
    assert twin.session.match is not env.session.match


def test_a_copy_after_the_episode_ended_is_ended_too() -> None:
    env = MiroSotEnv(max_episode_s=0.1)
    env.reset(seed=1)
    done = False
    while not done:
        *_, terminated, truncated, _ = env.step(np.zeros(6, np.float32))
        done = terminated or truncated
    twin = pickle.loads(pickle.dumps(env))
    with pytest.raises(RuntimeError, match="reset"):
        twin.step(np.zeros(6, np.float32))
    _same(env.reset(seed=2), twin.reset(seed=2))


def test_a_copy_is_independent_of_the_original() -> None:
    env = MiroSotEnv(observation="truth")
    env.reset(seed=1)
    twin = copy.deepcopy(env)
    before = env.session.match.snapshot.robot_pose.copy()
    for _ in range(10):
        twin.step(np.ones(6, np.float32))
    assert np.array_equal(env.session.match.snapshot.robot_pose, before)


@pytest.mark.parametrize("how", COPIES)
def test_a_scenario_file_or_object_env_copies(how: str) -> None:
    scenario = situation({"home1": (-0.3, 0.0, 0.0)}, ball=(0.0, 0.0), away="idle")
    for source in (scenario, ROOT / "scenarios" / "kickoff_3v3.yaml"):
        env = MiroSotEnv(source, observation="truth")
        env.reset(seed=2)
        acts = _actions(env.action_space, 10, 1)
        env.step(acts[0])
        twin = COPIES[how](env)
        for a in acts[1:]:
            _same(env.step(a), twin.step(a))


def test_gymnasium_s_wrapped_env_deep_copies() -> None:
    env = gym.make("mirosot_sim.envs:MiroSot-v0", max_episode_s=1.0)
    env.reset(seed=4)
    acts = _actions(env.action_space, 8, 2)
    env.step(acts[0])
    twin = copy.deepcopy(env)
    for a in acts[1:]:
        _same(env.step(a), twin.step(a))


@pytest.mark.parametrize("how", COPIES)
def test_the_parallel_env_copy_goes_on_as_the_original(how: str) -> None:
    env = parallel_env(action="velocity", max_episode_s=1.0)
    env.reset(seed=6)
    rng = np.random.default_rng(0)

    def actions() -> dict[str, np.ndarray]:
        return {a: rng.uniform(-1, 1, 2).astype(np.float32) for a in env.agents[:4]}  # some

    for _ in range(5):
        env.step(actions())
    twin = COPIES[how](env)
    assert twin.agents == env.agents
    for _ in range(10):
        given = actions()
        _same(env.step(given), twin.step(given))
    _same(env.reset(), twin.reset())


def test_the_aec_env_deep_copies() -> None:
    env = aec_env(max_episode_s=0.5)
    env.reset(seed=1)
    for _ in range(7):
        env.step(np.full(2, 0.3, np.float32))
    twin = copy.deepcopy(env)
    assert twin.agent_selection == env.agent_selection
    for _ in range(12):
        for e in (env, twin):
            e.step(np.full(2, -0.2, np.float32))
        _same(env.last(), twin.last())
