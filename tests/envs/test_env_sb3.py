"""envs.sb3: Gymnasium vector envs as Stable-Baselines3 VecEnvs (skipped without the sb3 extra):
shapes, terminal observations, time limits, seeds, attributes, frames, and PPO learning
through it."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecEnv, VecMonitor

import mirosot_sim.envs  # noqa: F401  (registers MiroSot-v0)
from mirosot_sim.envs.gym_env import MiroSotEnv
from mirosot_sim.envs.sb3 import SB3VecEnv

ENV_ID = "mirosot_sim.envs:MiroSot-v0"


def sync(n: int, mode: AutoresetMode = AutoresetMode.SAME_STEP, **kwargs: Any) -> Any:
    return gym.make_vec(
        ENV_ID, num_envs=n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode},
        **kwargs,
    )  # fmt: skip


@pytest.mark.parametrize("mode", [AutoresetMode.SAME_STEP, AutoresetMode.NEXT_STEP])
def test_steps_end_and_restart_as_sb3_expects(mode: AutoresetMode, goal: Any, mirror: Any) -> None:
    for scenario, goals in ((goal, True), (mirror, False)):
        kwargs = {"scenario": scenario, "frame_skip": 3, "max_episode_s": 0.3}
        env = SB3VecEnv(sync(2, mode, **kwargs))
        assert isinstance(env, VecEnv) and env.num_envs == 2
        assert env.observation_space.shape == (4 + 2 * 7,) and env.action_space.shape == (2,)
        env.seed(7)
        obs = env.reset()
        singles = [gym.make(ENV_ID, **kwargs) for _ in range(2)]
        expected = [s.reset(seed=7 + i)[0] for i, s in enumerate(singles)]
        np.testing.assert_array_equal(obs, np.stack(expected))
        assert obs.shape == (2, 18) and obs.dtype == np.float32
        ended = 0
        for _ in range(8):
            actions = np.full((2, 2), 0.5, np.float32)
            obs, rewards, dones, infos = env.step(actions)
            assert rewards.shape == (2,) and rewards.dtype == np.float32
            assert dones.shape == (2,) and dones.dtype == np.bool_ and len(infos) == 2
            for i, single in enumerate(singles):
                last, reward, term, trunc, info = single.step(actions[i])
                assert dones[i] == (term or trunc) and rewards[i] == np.float32(reward)
                assert infos[i]["TimeLimit.truncated"] == (trunc and not term)
                assert infos[i]["score"] == info["score"]
                if dones[i]:
                    ended += 1
                    np.testing.assert_array_equal(infos[i]["terminal_observation"], last)
                    assert trunc != goals and (info["score"]["home"] == 1) == goals
                    last, reset_info = single.reset()
                    assert env.reset_infos[i] == reset_info
                else:
                    assert "terminal_observation" not in infos[i]
                np.testing.assert_array_equal(obs[i], last)
        assert ended >= 2
        env.close()


def test_seeds_are_used_once_and_options_shared(mirror: Any) -> None:
    env = SB3VecEnv(sync(2, scenario=mirror))

    def match_seeds() -> list[int]:
        return [session.match.seed for session in env.get_attr("session")]

    assert env.seed(3) == [3, 4]
    env.reset()
    first = match_seeds()
    singles = [gym.make(ENV_ID, scenario=mirror) for _ in range(2)]
    for seed, single in zip((3, 4), singles, strict=True):
        single.reset(seed=seed)
    assert first == [s.unwrapped.session.match.seed for s in singles]
    env.seed(3)
    env.reset()
    assert match_seeds() == first
    env.reset()
    assert match_seeds() != first and len(set(match_seeds())) == 2  # unseeded: they go on
    env.set_options([{"a": 1}, {}])
    with pytest.raises(ValueError, match="same reset options"):
        env.reset()
    env.close()


def test_attributes_methods_and_wrappers_of_the_sub_envs(mirror: Any) -> None:
    env = SB3VecEnv(sync(3, scenario=mirror, max_episode_s=1.0))
    assert env.get_attr("team") == ["home"] * 3
    assert env.has_attr("observation_labels") and not env.has_attr("no_such_attribute")
    env.set_attr("team_note", "x", indices=[1])
    assert env.get_attr("team_note", indices=1) == ["x"]
    bases = env.env_method("get_wrapper_attr", "unwrapped", indices=[0, 2])
    assert len(bases) == 2 and all(isinstance(b, MiroSotEnv) for b in bases)
    assert env.env_is_wrapped(gym.wrappers.OrderEnforcing) == [True] * 3
    assert env.env_is_wrapped(gym.wrappers.TimeAwareObservation, indices=[0]) == [False]
    with pytest.raises(IndexError, match="env index 3"):
        env.get_attr("team", indices=[3])
    env.close()


class OwnVectorEnv(gym.vector.VectorEnv[Any, Any, Any]):
    """A vector env with no sub-envs and no call/get_attr (as a native one may be): a counter
    per env that ends its episode every third step, autoreset SAME_STEP."""

    def __init__(self, num_envs: int) -> None:
        self.num_envs = num_envs
        self.single_observation_space = gym.spaces.Box(0.0, 10.0, (1,), np.float32)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = gym.vector.utils.batch_space(
            self.single_observation_space, num_envs
        )
        self.action_space = gym.vector.utils.batch_space(self.single_action_space, num_envs)
        self.metadata = {"autoreset_mode": AutoresetMode.SAME_STEP}
        self.render_mode = None
        self.level = 1.0
        self.count = np.zeros(num_envs, np.float32)

    def reset(self, *, seed: Any = None, options: Any = None) -> tuple[np.ndarray, dict]:
        self.count[:] = 0.0
        return self.count[:, None], {}

    def step(self, actions: Any) -> tuple:
        self.count += 1.0
        ended = self.count >= 3.0
        infos: dict[str, Any] = {}
        rewards = self.count * self.level
        if ended.any():
            last = np.array([np.array([c]) for c in self.count], dtype=object)
            final_info = {"n": self.count.copy(), "_n": ended}
            infos = {"final_obs": last, "_final_obs": ended}
            infos |= {"final_info": final_info, "_final_info": ended}
            self.count[ended] = 0.0
        return self.count[:, None], rewards, ended, np.zeros_like(ended), infos


def test_a_vector_env_without_sub_envs() -> None:
    env = SB3VecEnv(OwnVectorEnv(2))
    assert env.get_attr("level", indices=[1]) == [1.0]
    env.set_attr("level", 2.0)
    assert env.get_attr("level") == [2.0, 2.0]
    with pytest.raises(ValueError, match="one 'level' for all its envs"):
        env.set_attr("level", 3.0, indices=[0])
    assert env.env_is_wrapped(gym.Wrapper) == [False, False]
    env.reset()
    held = env.step(np.zeros((2, 1), np.float32))[0]
    obs, rewards, dones, infos = env.step(np.zeros((2, 1), np.float32))
    np.testing.assert_array_equal(held, [[1.0], [1.0]])  # a copy: the env's buffer moved on
    np.testing.assert_array_equal(rewards, [4.0, 4.0])
    obs, rewards, dones, infos = env.step(np.zeros((2, 1), np.float32))
    assert dones.all() and obs.tolist() == [[0.0], [0.0]] and rewards.tolist() == [6.0, 6.0]
    assert [info["terminal_observation"].tolist() for info in infos] == [[3.0], [3.0]]
    assert [info["n"] for info in infos] == [3.0, 3.0]
    assert not any(info["TimeLimit.truncated"] for info in infos)
    with pytest.raises(TypeError, match=r"wraps a gymnasium\.vector\.VectorEnv"):
        SB3VecEnv(gym.make("CartPole-v1"))  # type: ignore[arg-type]


def test_render_tiles_the_frames(mirror: Any) -> None:
    env = SB3VecEnv(sync(2, scenario=mirror, render_mode="rgb_array", render_width_px=64))
    env.reset()
    frames = env.get_images()
    assert len(frames) == 2 and frames[0] is not None
    h, w, _ = frames[0].shape
    tiled = env.render()
    assert tiled is not None and tiled.shape == (2 * h, w, 3) and tiled.dtype == np.uint8
    np.testing.assert_array_equal(tiled[h:], frames[1])
    env.close()


def test_ppo_learns_a_few_hundred_steps_through_it(mirror: Any) -> None:
    torch = pytest.importorskip("torch")
    from stable_baselines3 import PPO
    from stable_baselines3.common.evaluation import evaluate_policy

    venv = sync(2, scenario=mirror, action="velocity", frame_skip=5, max_episode_s=0.5)
    env = VecMonitor(SB3VecEnv(venv))
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # on a shared machine more threads only compete
    try:
        model.learn(256)
    finally:
        torch.set_num_threads(threads)
    assert model.num_timesteps == 256
    assert len(model.ep_info_buffer) == 2 * (128 // 6)  # 128 steps an env, 6 an episode
    assert all(ep["l"] == 6 for ep in model.ep_info_buffer)
    mean, _ = evaluate_policy(model, env, n_eval_episodes=2, warn=False)
    assert np.isfinite(mean)
    env.close()


def test_the_training_example_runs_and_reports(capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util
    import json
    from pathlib import Path

    path = Path(__file__).parents[2] / "examples" / "train_sb3_shoot.py"
    spec = importlib.util.spec_from_file_location("train_sb3_shoot", path)
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    torch = pytest.importorskip("torch")
    threads = torch.get_num_threads()
    try:
        out = example.main(["--num-envs", "2", "--steps", "256", "--episodes", "2"])
    finally:
        torch.set_num_threads(threads)  # the example takes one
    err = capsys.readouterr()
    assert json.loads(err.out.strip().splitlines()[-1]) == out
    assert out["vectorization"] in ("vector_entry_point", "sync")  # sync until it is registered
    if out["vectorization"] == "sync":
        assert "training on --vectorization sync instead" in err.err
    assert out["train_steps"] >= 256 and out["eval_episodes"] == 2  # whole rollouts
    assert 0 <= out["eval_goals"] <= 2 and 0.0 < out["eval_mean_episode_s"] <= 4.0
