"""Train one MiroSot robot with Stable-Baselines3 PPO to shoot the ball into the goal, on the
vector env, in under ten minutes on one core; then count its goals in 20 episodes.

The task (``DRILL`` below): one home robot and the ball, no opponents. The robot starts near the
centre line; the ball lies in the opponents' half, off the goal's axis. The agent acts at the
``velocity`` level (forward speed and turn rate, shaped to what the wheels' friction allows)
every 5 camera ticks (12 decisions a second) and observes the vision estimate (noise, latency,
dropouts: different for every seed) in its own frame. An episode ends at a goal or after 4
simulated seconds (48 decisions).
Reward: 5 for a goal, + ``ball_progress`` (metres the ball came closer to the goal it attacks)
+ 0.5 x ``ball_approach`` (metres the robot came closer to the ball). Going straight at the ball
would push it into the side wall: the robot has to come round behind it, which the goal's
weight (against the shaping's 0.4 m or so in all) makes worth learning.

Needs ``pip install 'mirosot-sim[rl,sb3]'`` (stable-baselines3 and torch). Run from the
repository's top directory::

    python examples/train_sb3_shoot.py                      # the native vector env
    python examples/train_sb3_shoot.py --vectorization sync # B single envs in a loop

It trains until ``--steps`` env steps or ``--minutes`` of wall time, whichever comes first,
evaluates the deterministic policy on ``--episodes`` episodes with seeds it never trained on,
and prints one JSON line: the training's wall time and steps, the goals scored, the options.
``--save FILE.zip`` keeps the policy (``PPO.load(FILE)``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

import gymnasium as gym

import mirosot_sim.envs  # noqa: F401  (registers MiroSot-v0)
from mirosot_sim.config import parse_yaml
from mirosot_sim.match.scenario import Scenario, scenario_from_item

DRILL = """
name: shoot_drill
duration_s: 60.0
teams: {home: idle, away: idle}
placement:
  home1: {x: 0.05, y: -0.10, heading_deg: 20}
  ball: {x: 0.40, y: 0.15}
"""

ENV_KWARGS: dict[str, Any] = {
    "action": "velocity",
    "frame_skip": 5,
    "max_episode_s": 4.0,
    "reward": {"goal": 5.0, "ball_progress": 1.0, "ball_approach": 0.5},
}

PPO_KWARGS: dict[str, Any] = {
    "n_steps": 128,  # per env: a rollout of 128 x num_envs steps
    "batch_size": 256,
    "n_epochs": 10,
    "gamma": 0.99,
    "gae_lambda": 0.95,
    "learning_rate": 3e-4,
    "ent_coef": 0.0,
    "policy_kwargs": {"net_arch": [64, 64], "log_std_init": -0.5},
}

#: Evaluation seeds start here: training resets draw from the training seed, never these.
EVAL_SEED = 1_000_000
VECTORIZATIONS = ("vector_entry_point", "sync", "async")


def drill() -> Scenario:
    return scenario_from_item(parse_yaml(DRILL, "<shoot_drill>"), name="shoot_drill")


def make_vector_env(mode: str, num_envs: int) -> tuple[gym.vector.VectorEnv[Any, Any, Any], str]:
    """The vector env in ``mode``; the native one falls back to ``sync`` (said on stderr) where
    this install has none yet."""
    from gymnasium.vector import AutoresetMode

    kwargs: dict[str, Any] = {"scenario": drill(), **ENV_KWARGS}
    if mode == "vector_entry_point":
        try:
            venv = gym.make_vec(
                "mirosot_sim.envs:MiroSot-v0", num_envs=num_envs, vectorization_mode=mode, **kwargs
            )
            return venv, mode
        except gym.error.Error as exc:
            print(
                f"MiroSot-v0 has no native vector env in this install ({exc}); "
                "training on --vectorization sync instead",
                file=sys.stderr,
            )
            mode = "sync"
    venv = gym.make_vec(
        "mirosot_sim.envs:MiroSot-v0",
        num_envs=num_envs,
        vectorization_mode=mode,
        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP},
        **kwargs,
    )
    return venv, mode


def evaluate(model: Any, episodes: int) -> tuple[int, float]:
    """Goals scored in ``episodes`` episodes (deterministic actions, fresh seeds) and the mean
    episode length in simulated seconds."""
    env = gym.make("mirosot_sim.envs:MiroSot-v0", scenario=drill(), **ENV_KWARGS)
    goals, seconds = 0, 0.0
    for k in range(episodes):
        obs, info = env.reset(seed=EVAL_SEED + k)
        done = False
        while not done:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        goals += int(info["score"]["home"] > 0)
        seconds += info["t_s"]
    env.close()
    return goals, seconds / episodes


def main(argv: list[str] | None = None) -> dict[str, Any]:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor

    from mirosot_sim.envs.sb3 import SB3VecEnv

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--vectorization", choices=VECTORIZATIONS, default="vector_entry_point")
    p.add_argument("--num-envs", type=int, default=8, help="matches stepped together (8)")
    p.add_argument("--steps", type=int, default=300_000, help="env steps of training (300000)")
    p.add_argument("--minutes", type=float, default=9.0, help="wall-time cap of training (9)")
    p.add_argument("--episodes", type=int, default=20, help="evaluation episodes (20)")
    p.add_argument("--seed", type=int, default=0, help="training seed (0)")
    p.add_argument("--save", default=None, help="save the policy to this .zip")
    args = p.parse_args(argv)

    torch.set_num_threads(1)  # one core: the env and the small networks share it
    venv, mode = make_vector_env(args.vectorization, args.num_envs)
    env = VecMonitor(SB3VecEnv(venv))
    model = PPO("MlpPolicy", env, seed=args.seed, device="cpu", verbose=0, **PPO_KWARGS)

    deadline = time.perf_counter() + 60.0 * args.minutes

    class WallClock(BaseCallback):  # type: ignore[misc]
        def _on_step(self) -> bool:
            return time.perf_counter() < deadline

    t0 = time.perf_counter()
    model.learn(args.steps, callback=WallClock())
    train_s = time.perf_counter() - t0
    env.close()
    goals, mean_s = evaluate(model, args.episodes)
    if args.save:
        model.save(args.save)
    out = {
        "task": "shoot_drill",
        "algorithm": "PPO",
        "vectorization": mode,
        "num_envs": args.num_envs,
        "train_steps": int(model.num_timesteps),
        "train_wall_s": round(train_s, 1),
        "train_steps_per_s": round(model.num_timesteps / train_s, 1),
        "eval_episodes": args.episodes,
        "eval_goals": goals,
        "eval_mean_episode_s": round(mean_s, 3),
        "seed": args.seed,
    }
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main()
