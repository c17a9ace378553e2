"""MiroSot-v0: Gymnasium's own checker, vector envs, frames, seeds, frames of reference, actions,
rewards and episode ends."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mirosot_sim.envs  # noqa: F401  (registers MiroSot-v0)
from mirosot_sim.envs.gym_env import MiroSotEnv
from mirosot_sim.envs.layout import BALL_SIZE, ROBOT_SIZE

ENV_ID = "mirosot_sim.envs:MiroSot-v0"
SHORT = {"opponent": "idle", "max_episode_s": 0.5}


@pytest.mark.parametrize("action", ["wheels", "velocity", "command"])
def test_check_env_passes_with_warnings_as_errors(action: str) -> None:
    env = gym.make(ENV_ID, action=action, render_mode="rgb_array", **SHORT).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    env.close()


def test_make_registers_the_id_and_documents_the_spaces() -> None:
    env = gym.make(ENV_ID, action="command", **SHORT)
    base = env.unwrapped
    assert isinstance(base, MiroSotEnv)
    assert env.action_space.shape == (3 * 4,)  # 3 robots x (x, y, heading, speed)
    assert env.observation_space.shape == (BALL_SIZE + 6 * ROBOT_SIZE,)  # 46
    assert env.observation_space.dtype == np.float32
    assert base.observation_labels[:5] == ["ball.x", "ball.y", "ball.vx", "ball.vy", "home1.x"]
    assert base.observation_labels[-1] == "away3.omega"
    env.close()


@pytest.mark.parametrize("vector", [gym.vector.SyncVectorEnv, gym.vector.AsyncVectorEnv])
def test_vector_envs_of_two(vector: type) -> None:
    envs = vector([lambda: gym.make(ENV_ID, **SHORT) for _ in range(2)])
    obs, _ = envs.reset(seed=3)
    assert obs.shape == (2, 46)
    steps = 0
    for _ in range(40):  # 0.5 s = 30 ticks: both truncate and autoreset once
        obs, reward, _term, trunc, _ = envs.step(envs.action_space.sample())
        steps += 1
        assert obs.shape == (2, 46) and reward.shape == (2,)
        if trunc.all():
            break
    assert steps == 30
    envs.close()


def test_rgb_array_frames_and_render_fps() -> None:
    env = MiroSotEnv(render_mode="rgb_array", frame_skip=2, render_width_px=320, **SHORT)
    assert env.metadata["render_fps"] == 30.0
    env.reset(seed=0)
    first = env.render()
    assert first is not None and first.dtype == np.uint8 and first.ndim == 3
    assert first.shape[1] == 320 and first.shape[2] == 3
    for _ in range(10):
        env.step(np.ones(6, dtype=np.float32))  # full speed ahead
    later = env.render()
    assert later is not None and later.shape == first.shape
    assert int(np.count_nonzero(np.any(later != first, axis=2))) > 100  # the robots moved
    env.close()


def test_human_mode_needs_a_display(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="no display: use --video or --replay"):
        MiroSotEnv(render_mode="human")


def _rollout(env: MiroSotEnv, seed: int, n: int) -> np.ndarray:
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(99)  # the same actions whatever the env seed
    out = [obs]
    for _ in range(n):
        obs, *_ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(obs)
    return np.array(out)


def test_same_seed_same_actions_bit_identical_other_seed_differs() -> None:
    env = MiroSotEnv(opponent="default", max_episode_s=5.0)
    a, b, c = _rollout(env, 7, 20), _rollout(env, 7, 20), _rollout(env, 8, 20)
    assert a.tobytes() == b.tobytes()
    assert np.abs(a - c).max() > 1e-4  # vision noise and the opponents' draws differ
    fresh = _rollout(MiroSotEnv(opponent="default", max_episode_s=5.0), 7, 20)
    assert fresh.tobytes() == a.tobytes()  # and a fresh env agrees


def test_each_team_observes_in_its_own_frame(mirror) -> None:  # type: ignore[no-untyped-def]
    home = MiroSotEnv(mirror, team="home", observation="truth")
    away = MiroSotEnv(mirror, team="away", observation="truth")
    oh, _ = home.reset(seed=0)
    oa, _ = away.reset(seed=0)
    # the placement is symmetric about the centre: each team sees the same picture
    np.testing.assert_array_equal(oh, oa)
    x_scale = 1.0 / (0.75 + 0.10)
    assert oh[BALL_SIZE] == pytest.approx(-0.40 * x_scale)  # own robot on its own half (-x)
    assert oh[BALL_SIZE + 2] == pytest.approx(math.sin(math.radians(-25)), abs=1e-6)
    for _ in range(30):  # both drive straight ahead
        oh, *_ = home.step(np.array([1.0, 1.0], dtype=np.float32))
        oa, *_ = away.step(np.array([1.0, 1.0], dtype=np.float32))
    np.testing.assert_allclose(oh, oa, atol=1e-5)
    assert oh[BALL_SIZE + 4] > 0.3  # own vx in its own frame: towards the opponents' goal


def test_wheels_action_drives_at_the_wheel_limit_fraction(mirror) -> None:  # type: ignore[no-untyped-def]
    env = MiroSotEnv(mirror, observation="truth", action="wheels")
    env.reset(seed=0)
    for _ in range(25):  # 0.42 s: up to speed, short of the ball
        obs, *_ = env.step(np.array([0.4, 0.4], dtype=np.float32))
    vx, vy = obs[BALL_SIZE + 4 : BALL_SIZE + 6] * 2.5
    assert math.hypot(vx, vy) == pytest.approx(0.4 * 2.5, rel=0.05)  # 1.0 m/s


def test_velocity_action_reaches_speed_and_turn_rate(mirror) -> None:  # type: ignore[no-untyped-def]
    env = MiroSotEnv(mirror, observation="truth", action="velocity")
    env.reset(seed=0)
    for _ in range(60):
        obs, *_ = env.step(np.array([0.2, 0.1], dtype=np.float32))
    vx, vy = obs[BALL_SIZE + 4 : BALL_SIZE + 6] * 2.5
    omega = obs[BALL_SIZE + 6] * 2.0 * 2.5 / 0.066
    assert math.hypot(vx, vy) == pytest.approx(0.5, rel=0.1)  # 0.2 x 2.5 m/s
    assert omega == pytest.approx(0.1 * 4.0 * math.pi, rel=0.1)  # 1.26 rad/s


def test_command_action_plans_to_the_target_pose(mirror) -> None:  # type: ignore[no-untyped-def]
    env = MiroSotEnv(mirror, observation="truth", action="command")
    env.reset(seed=0)
    hl, hw = 0.75 - 0.0375, 0.65 - 0.0375
    target = np.array([-0.2 / hl, -0.3 / hw, 0.5, -1.0], dtype=np.float32)  # heading pi/2, stop
    for _ in range(240):  # 4 s
        obs, *_ = env.step(target)
    x, y = obs[BALL_SIZE] * 0.85, obs[BALL_SIZE + 1] * 0.65
    heading = math.atan2(obs[BALL_SIZE + 2], obs[BALL_SIZE + 3])
    assert math.hypot(x + 0.2, y + 0.3) < 0.03
    assert abs(heading - math.pi / 2) < math.radians(10)


def test_goal_terminates_with_plus_one_and_minus_one(goal) -> None:  # type: ignore[no-untyped-def]
    for team, sign in (("home", 1.0), ("away", -1.0)):
        env = MiroSotEnv(goal, team=team, reward={"goal": 1.0, "ball_progress": 0.0})
        env.reset(seed=0)
        total, steps, terminated, info = 0.0, 0, False, {}
        while not terminated:
            _, r, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
            total += r
            steps += 1
            assert not truncated
        assert total == sign
        assert info["score"] == {"home": 1, "away": 0}
        assert info["reward_terms"]["goal"] == sign
        assert [e["kind"] for e in info["events"]] == ["goal", "kickoff"]
        assert info["restart"] == "kickoff"
        assert steps < 30  # the ball is in within half a second


def test_without_end_on_goal_play_goes_on_to_the_match_end(goal) -> None:  # type: ignore[no-untyped-def]
    env = MiroSotEnv(goal, end_on_goal=False, frame_skip=6)
    env.reset(seed=0)
    steps, terminated, info = 0, False, {}
    while not terminated:
        _, _, terminated, _truncated, info = env.step(np.zeros(2, dtype=np.float32))
        steps += 1
    assert steps == 50  # 5 s at 10 steps/s
    assert info["t_s"] == pytest.approx(5.0)
    assert info["score"]["home"] == 1


def test_truncated_at_max_episode_s_and_frame_skip_ticks(mirror) -> None:  # type: ignore[no-untyped-def]
    env = MiroSotEnv(mirror, frame_skip=4, max_episode_s=1.0)
    _, info = env.reset(seed=0)
    assert info["t_s"] == 0.0
    n, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
        n += 1
        assert info["t_s"] == pytest.approx(n * 4 / 60)
        assert not terminated
    assert n == 15
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(2, dtype=np.float32))


def test_shaping_terms_sum_to_the_potential_change(mirror) -> None:  # type: ignore[no-untyped-def]
    weights = {"ball_approach": 1.0, "energy": 0.5}
    env = MiroSotEnv(mirror, observation="truth", reward=weights)
    env.reset(seed=0)
    approach = energy = total = 0.0
    for _ in range(25):
        _, r, _, _, info = env.step(np.array([0.4, 0.4], dtype=np.float32))
        approach += info["reward_terms"]["ball_approach"]
        energy += info["reward_terms"]["energy"]
        total += r
    start = math.hypot(0.40, 0.20)
    snap = env.session.match.snapshot
    end = math.hypot(*(snap.robot_pose[0, :2] - snap.ball_position))
    assert approach == pytest.approx(start - end, abs=1e-9)
    assert approach > 0.2  # it drove towards the ball
    assert -0.16 * 25 / 60 < energy < -0.8 * 0.16 * 25 / 60  # 0.4^2 for 25 ticks, less the ramp
    assert total == pytest.approx(approach + 0.5 * energy)


def test_bad_options_are_refused() -> None:
    with pytest.raises(ValueError, match="action"):
        MiroSotEnv(action="torque")
    with pytest.raises(ValueError, match="observation"):
        MiroSotEnv(observation="oracle")
    with pytest.raises(ValueError, match="reward term"):
        MiroSotEnv(reward={"style": 1.0})
    with pytest.raises(ValueError, match="frame_skip"):
        MiroSotEnv(frame_skip=0)
    with pytest.raises(ValueError, match="team"):
        MiroSotEnv(team="referee")


def test_the_core_never_imports_gymnasium_or_pettingzoo() -> None:
    code = (
        "import sys, mirosot_sim, mirosot_sim.match.loop, mirosot_sim.cli, mirosot_sim.render;"
        "from mirosot_sim.match.loop import run_match;"
        "assert 'gymnasium' not in sys.modules and 'pettingzoo' not in sys.modules;"
        "import mirosot_sim.envs;"
        "assert 'gymnasium' in sys.modules and 'pettingzoo' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_own_frame_follows_the_change_of_ends_at_half_time(make_scenario) -> None:  # type: ignore[no-untyped-def]
    halves = make_scenario(
        """
        duration_s: 2.0
        config:
          vision: {enabled: false}
          rules: {half_duration_s: 0.5, halves: 2}
        teams: {home: idle, away: idle}
        """,
        "halves",
    )
    env = MiroSotEnv(halves, observation="truth", end_on_goal=False)
    obs, _ = env.reset(seed=0)
    own_x = obs[BALL_SIZE : BALL_SIZE + 3 * ROBOT_SIZE : ROBOT_SIZE]
    assert (own_x < 0).all()  # the kick-off formation: own half, at -x in the own frame
    kinds: list[str] = []
    while "half_time" not in kinds:
        obs, *_, info = env.step(np.zeros(6, dtype=np.float32))
        kinds += [e["kind"] for e in info["events"]]
    field_x = env.session.match.snapshot.robot_pose[:3, 0]
    assert (field_x > 0).all()  # home now defends the goal at +x ...
    own_x = obs[BALL_SIZE : BALL_SIZE + 3 * ROBOT_SIZE : ROBOT_SIZE]
    assert (own_x < 0).all()  # ... and still sees its own goal at -x


def test_velocity_targets_are_shaped_every_tick_of_a_step(mirror) -> None:  # type: ignore[no-untyped-def]
    action = np.array([0.3, -0.1], dtype=np.float32)
    runs = []
    for frame_skip, steps in ((1, 30), (5, 6)):
        env = MiroSotEnv(mirror, observation="truth", action="velocity", frame_skip=frame_skip)
        env.reset(seed=0)
        for _ in range(steps):
            obs, *_ = env.step(action)
        runs.append(obs)
    # the same 30 ticks either way: the traction shaping does not wait for the next action
    assert runs[0].tobytes() == runs[1].tobytes()
    speed = math.hypot(*runs[1][BALL_SIZE + 4 : BALL_SIZE + 6]) * 2.5
    assert speed == pytest.approx(0.3 * 2.5, rel=0.1)  # up to 0.75 m/s in half a second


def test_the_middle_league_layouts_have_five_robots_a_side() -> None:
    env = gym.make(ENV_ID, scenario="scenarios/kickoff_5v5.yaml", action="command", **SHORT)
    assert env.action_space.shape == (5 * 4,)  # 5 robots x (x, y, heading, speed)
    assert env.observation_space.shape == (BALL_SIZE + 10 * ROBOT_SIZE,)  # 74
    labels = env.unwrapped.observation_labels
    assert labels[4] == "home1.x" and labels[-1] == "away5.omega"
    obs, _ = env.reset(seed=0)
    assert obs.shape == (74,) and np.all(np.abs(obs) <= 1.0)
    env.close()
