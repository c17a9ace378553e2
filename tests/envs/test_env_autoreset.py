"""envs.autoreset: a Gymnasium vector env's steps read env by env, in every autoreset mode, equal
to single envs stepped and reset by hand (no learning library needed)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mirosot_sim.envs  # noqa: F401  (registers MiroSot-v0)
from mirosot_sim.envs.autoreset import autoreset_mode, reset_all, split_infos, step_and_restart

ENV_ID = "mirosot_sim.envs:MiroSot-v0"
MODES = [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP, AutoresetMode.DISABLED]


def test_split_infos_follows_the_masks_nested_dicts_and_rows() -> None:
    infos = {
        "t_s": np.array([0.5, 0.0, 1.5]),
        "_t_s": np.array([True, False, True]),
        "score": {"home": np.array([1, 0, 2]), "_home": np.array([True, True, True])},
        "_score": np.array([True, True, False]),
        "pos": np.arange(6.0).reshape(3, 2),
        "_pos": np.ones(3, dtype=bool),
        "events": np.array([["goal"], [], None], dtype=object),
        "_events": np.array([True, True, False]),
        "run": "shared",
    }
    out = split_infos(infos, 3)
    assert out[0] == {
        "t_s": 0.5, "score": {"home": 1}, "pos": out[0]["pos"], "events": ["goal"], "run": "shared",
    }  # fmt: skip
    assert out[1].keys() == {"score", "pos", "events", "run"}
    assert out[2].keys() == {"t_s", "pos", "run"}
    assert type(out[0]["t_s"]) is float and type(out[0]["score"]["home"]) is int
    np.testing.assert_array_equal(out[2]["pos"], [4.0, 5.0])
    out[2]["pos"][0] = -1.0  # a row is the env's own copy
    assert infos["pos"][2, 0] == 4.0


def test_autoreset_mode_reads_the_metadata() -> None:
    venv = gym.make_vec("CartPole-v1", num_envs=2, vectorization_mode="sync")
    assert autoreset_mode(venv) == AutoresetMode.NEXT_STEP
    venv.metadata = {"autoreset_mode": "SameStep"}
    assert autoreset_mode(venv) == AutoresetMode.SAME_STEP
    venv.metadata = {}
    assert autoreset_mode(venv) == AutoresetMode.NEXT_STEP  # Gymnasium's default
    venv.metadata = {"autoreset_mode": "sometimes"}
    with pytest.raises(ValueError, match=r"autoreset_mode.*'sometimes'"):
        autoreset_mode(venv)
    venv.close()


def test_reset_all_takes_one_options_dict_and_the_seeds() -> None:
    venv = gym.make_vec("CartPole-v1", num_envs=2, vectorization_mode="sync")
    with pytest.raises(ValueError, match="same reset options"):
        reset_all(venv, [None, None], [{"a": 1}, {}])
    obs, infos = reset_all(venv, [4, 9], [{}, {}])
    single = [gym.make("CartPole-v1").reset(seed=s)[0] for s in (4, 9)]
    np.testing.assert_array_equal(obs, np.stack(single))
    assert infos == [{}, {}]
    venv.close()


def reference(make: Any, seeds: list[int], actions: list[np.ndarray]) -> list[list[tuple]]:
    """Each env alone: reset with its seed, stepped, reset at once (unseeded) when it ends."""
    out = []
    for i, seed in enumerate(seeds):
        env = make()
        env.reset(seed=seed)
        rows = []
        for a in actions:
            obs, reward, term, trunc, info = env.step(a[i])
            final = reset_info = None
            if term or trunc:
                final = obs
                obs, reset_info = env.reset()
            rows.append((obs, reward, term, trunc, info, final, reset_info))
        env.close()
        out.append(rows)
    return out


def check_against_reference(
    venv: Any, seeds: list[int], actions: list[np.ndarray], ref: list[list[tuple]]
) -> tuple[int, int]:
    """Step ``venv`` through ``step_and_restart``; returns the episodes terminated and cut."""
    reset_all(venv, seeds, [{}] * len(seeds))
    ended = [0, 0]
    for t, a in enumerate(actions):
        out = step_and_restart(venv, a)
        for i, rows in enumerate(ref):
            obs, reward, term, trunc, info, final, reset_info = rows[t]
            np.testing.assert_array_equal(out.obs[i], obs)
            assert (out.rewards[i], out.terminated[i], out.truncated[i]) == (reward, term, trunc)
            assert out.infos[i] == info
            if final is None:
                assert out.final_obs[i] is None and out.reset_infos[i] is None
            else:
                ended[0 if term else 1] += 1
                np.testing.assert_array_equal(out.final_obs[i], final)
                assert out.reset_infos[i] == reset_info
    return ended[0], ended[1]


@pytest.mark.parametrize(
    ("vectorization", "mode"),
    [("sync", m) for m in MODES] + [("async", AutoresetMode.NEXT_STEP)],
    ids=lambda v: v if isinstance(v, str) else v.name,
)
def test_episodes_ending_at_different_steps_equal_single_envs(
    vectorization: str, mode: AutoresetMode
) -> None:
    rng = np.random.default_rng(0)
    actions = [rng.integers(0, 2, size=3) for _ in range(120)]
    seeds = [11, 12, 13]
    ref = reference(lambda: gym.make("CartPole-v1"), seeds, actions)
    venv = gym.make_vec(
        "CartPole-v1", num_envs=3, vectorization_mode=vectorization,
        vector_kwargs={"autoreset_mode": mode},
    )  # fmt: skip
    assert sum(check_against_reference(venv, seeds, actions, ref)) >= 6
    venv.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.name)
def test_mirosot_goals_and_time_limits_equal_single_envs(
    mode: AutoresetMode, goal: Any, mirror: Any
) -> None:
    for scenario, ends in ((goal, (4, 0)), (mirror, (0, 2))):  # goals; the time limit
        kwargs = {"scenario": scenario, "frame_skip": 3, "max_episode_s": 0.3}
        rng = np.random.default_rng(1)
        actions = [rng.uniform(-1, 1, size=(2, 2)).astype(np.float32) for _ in range(8)]
        ref = reference(lambda kw=kwargs: gym.make(ENV_ID, **kw), [5, 6], actions)
        venv = gym.make_vec(
            ENV_ID, num_envs=2, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode},
            **kwargs,
        )  # fmt: skip
        assert check_against_reference(venv, [5, 6], actions, ref) == ends
        venv.close()
