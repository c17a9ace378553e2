"""ActionBox: Box's samples, sample for sample, for a seeded space; Box's own sample otherwise."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from mirosot_sim.envs.gym_env import MiroSotEnv
from mirosot_sim.envs.spaces import ActionBox

BOUNDS = [
    (-1.0, 1.0, (6,), np.float32),  # the envs' action spaces
    (np.array([-3.25, 0.1, -1e-3]), np.array([7.75, 0.2, 5.0]), (3,), np.float64),
    (-2.5, 0.5, (2, 3), np.float32),
]


@pytest.mark.parametrize(("low", "high", "shape", "dtype"), BOUNDS)
def test_a_seeded_action_box_samples_what_a_seeded_box_samples(
    low: object, high: object, shape: tuple[int, ...], dtype: type
) -> None:
    box = gym.spaces.Box(low, high, shape, dtype)  # type: ignore[arg-type]
    fast = ActionBox(low, high, shape, dtype)  # type: ignore[arg-type]
    assert fast == box
    box.seed(7)
    fast.seed(7)
    for _ in range(2000):
        want, got = box.sample(), fast.sample()
        assert got.dtype == want.dtype and got.shape == want.shape
        assert np.array_equal(got, want)
        assert fast.contains(got)
    assert box.np_random.random() == fast.np_random.random()  # the generators kept in step


def test_an_unbounded_action_box_samples_as_box_does() -> None:
    low, high = np.array([-1.0, -np.inf]), np.array([1.0, 2.0])
    box, fast = gym.spaces.Box(low, high, dtype=np.float64), ActionBox(low, high, dtype=np.float64)
    box.seed(3)
    fast.seed(3)
    for _ in range(200):
        assert np.array_equal(fast.sample(), box.sample())


def test_the_env_acts_in_an_action_box() -> None:
    env = MiroSotEnv(opponent="idle", max_episode_s=0.1)
    assert isinstance(env.action_space, ActionBox)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    env.close()
