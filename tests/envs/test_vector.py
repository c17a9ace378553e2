"""The native vector env: make_vec, Gymnasium's vector conventions, trajectories equal to B single
envs bit for bit (SyncVectorEnv in the same autoreset mode as the reference), seeds, self-play,
bad input, frames; the batched observation and decoding pinned to the single env's."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.utils.passive_env_checker import (
    check_action_space,
    check_observation_space,
    env_reset_passive_checker,
)
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

import mirosot_sim.envs  # noqa: F401  (registers MiroSot-v0)
from mirosot_sim.envs.actions import ActionCodec
from mirosot_sim.envs.batched import ALL, FieldStateBatch, LayoutBatch
from mirosot_sim.envs.gym_env import MATCH_SEEDS, MiroSotEnv
from mirosot_sim.envs.layout import FieldState, layout
from mirosot_sim.envs.session import TEAMS, Session, kickoff_scenario, options, resolve_scenario
from mirosot_sim.envs.vector import MiroSotVectorEnv, tile
from mirosot_sim.match.scenario import Scenario

ENV_ID = "mirosot_sim.envs:MiroSot-v0"
#: The ball rolling into the away goal (a goal within a second), the camera and the estimator on
#: (their noise: the seeds matter).
VISION_GOAL = """
duration_s: 5.0
teams: {home: idle, away: idle}
placement:
  home1: {x: -0.50, y: 0.40}
  away1: {x: 0.50, y: 0.40, heading_deg: 180}
  ball: {x: 0.55, y: 0.0, vx: 1.5, vy: 0.0}
"""


def make_vec(num_envs: int, **kwargs: object) -> MiroSotVectorEnv:
    env = gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    assert isinstance(env, MiroSotVectorEnv)
    return env


def reference(num_envs: int, **kwargs: object) -> gym.vector.SyncVectorEnv:
    """B single MiroSot-v0 envs in Gymnasium's own vector env, in the same autoreset mode."""
    return gym.vector.SyncVectorEnv(
        [lambda: MiroSotEnv(**kwargs) for _ in range(num_envs)],  # type: ignore[arg-type]
        autoreset_mode=AutoresetMode.SAME_STEP,
    )


def play_both(num_envs: int, steps: int, seed: int, **kwargs: object) -> tuple[int, int]:
    """Step the vector env and the reference with the same actions; every step's whole result
    (observations, rewards, ends, infos with the final observations and infos) must be equal
    bit for bit. Returns the episode ends and the goals seen."""
    vec, ref = make_vec(num_envs, **kwargs), reference(num_envs, **kwargs)
    assert data_equivalence(vec.reset(seed=seed), ref.reset(seed=seed), exact=True)
    space = vec.action_space
    space.seed(seed)
    ends = goals = 0
    for n in range(steps):
        action = space.sample()
        got, want = vec.step(action), ref.step(action)
        for k, name in enumerate(("obs", "reward", "terminated", "truncated", "info")):
            assert data_equivalence(got[k], want[k], exact=True), f"step {n}: {name} differs"
        ends += int((got[2] | got[3]).sum())
        goals += int(np.abs(got[4]["reward_terms"]["goal"]).sum())
        if "final_info" in got[4]:
            goals += int(np.abs(got[4]["final_info"]["reward_terms"]["goal"]).sum())
    vec.close()
    ref.close()
    return ends, goals


def test_make_vec_gives_the_native_vector_env_with_the_single_env_spaces() -> None:
    env = make_vec(3, opponent="idle", action="command")
    single = MiroSotEnv(opponent="idle", action="command")
    assert env.num_envs == 3 and env.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    assert env.single_observation_space == single.observation_space
    assert env.single_action_space == single.action_space
    assert env.observation_space == batch_space(single.observation_space, 3)
    assert env.action_space == batch_space(single.action_space, 3)
    assert env.observation_labels == single.observation_labels
    # the registered id defaults to it too (Gymnasium prefers a vector entry point)
    assert isinstance(gym.make_vec(ENV_ID, num_envs=2, opponent="idle"), MiroSotVectorEnv)
    with warnings.catch_warnings():  # Gymnasium's passive checks that apply to a vector env
        warnings.simplefilter("error")
        for space in (env.single_observation_space, env.observation_space):
            check_observation_space(space)
        for space in (env.single_action_space, env.action_space):
            check_action_space(space)
        obs, info = env_reset_passive_checker(env, seed=0)  # type: ignore[arg-type]
    assert obs in env.observation_space and info["_score"].all()
    obs, reward, terminated, truncated, _ = env.step(env.action_space.sample())
    assert obs in env.observation_space and reward.shape == terminated.shape == (3,)
    assert reward.dtype == np.float64 and truncated.dtype == np.bool_


def test_trajectories_equal_single_envs_bit_for_bit_across_goals_and_autoresets(
    make_scenario,  # type: ignore[no-untyped-def]
) -> None:
    sc = make_scenario(VISION_GOAL, "vision-goal")
    reward = {"goal": 1.0, "ball_progress": 0.5, "energy": 0.1, "ball_approach": 0.2}
    ends, goals = play_both(3, 120, 5, scenario=sc, max_episode_s=1.0, frame_skip=3, reward=reward)
    assert ends >= 6 and goals >= 3  # crossed goals and autoresets, mid frame-skip too


def test_a_batch_of_one_equals_the_single_env_bit_for_bit_with_every_term_weighted(
    make_scenario,  # type: ignore[no-untyped-def]
) -> None:
    sc = make_scenario(VISION_GOAL, "vision-goal")  # B = 1: its own read, info and reward sum
    reward = {"goal": 1.0, "ball_progress": 0.5, "energy": 0.1, "ball_approach": 0.2}
    ends, goals = play_both(1, 120, 7, scenario=sc, max_episode_s=1.0, frame_skip=3, reward=reward)
    assert ends >= 2 and goals >= 1


# row by row, the whole-batch decoding, the away team acting
@pytest.mark.parametrize(("num_envs", "team"), [(1, "home"), (9, "home"), (2, "away")])
def test_trajectories_equal_single_envs_against_the_default_team(num_envs: int, team: str) -> None:
    kwargs = {"opponent": "default", "team": team, "max_episode_s": 0.25, "frame_skip": 2}
    ends, _ = play_both(num_envs, 40, 2, **kwargs)
    assert ends >= num_envs


def test_velocity_and_truth_trajectories_equal_single_envs() -> None:
    kwargs = {"action": "velocity", "observation": "truth", "reward": {"ball_approach": 1.0}}
    ends, _ = play_both(2, 45, 9, opponent="idle", max_episode_s=0.3, frame_skip=2, **kwargs)
    assert ends >= 2


def test_seeds_as_gymnasium_takes_them() -> None:
    env = make_vec(3, opponent="idle", max_episode_s=0.25)
    by_int, _ = env.reset(seed=7)
    seeds = env.np_random_seeds
    by_list, _ = env.reset(seed=[7, 8, 9])
    assert seeds == env.np_random_seeds == (7, 8, 9) and np.array_equal(by_int, by_list)
    single = MiroSotEnv(opponent="idle", max_episode_s=0.25)
    assert np.array_equal(single.reset(seed=8)[0], by_list[1])
    env.reset(seed=None)  # keeps the generators (as a single env's reset(seed=None))
    drawn_a, drawn_b = make_vec(2, opponent="idle"), make_vec(2, opponent="idle")
    drawn_a.reset()
    drawn_b.reset()
    assert drawn_a.np_random_seeds != drawn_b.np_random_seeds  # None draws
    with pytest.raises(ValueError, match="num_envs=3 entries, got 2"):
        env.reset(seed=[1, 2])
    with pytest.raises(ValueError, match="seed of sub-env 1 must be"):
        env.reset(seed=[1, -2, 3])


def test_reset_mask_resets_those_sub_envs_only() -> None:
    env = make_vec(2, opponent="idle")
    first, _ = env.reset(seed=1)
    for _ in range(5):
        env.step(env.action_space.sample())
    moved = env.step(env.action_space.sample())[0]
    again, info = env.reset(seed=[1, None], options={"reset_mask": np.array([True, False])})
    assert np.array_equal(again[0], first[0]) and np.array_equal(again[1], moved[1])
    assert info["_t_s"].tolist() == [True, False]


def test_self_play_is_match_i_home_and_away_as_sub_envs_2i_and_2i_plus_1(
    make_scenario,  # type: ignore[no-untyped-def]
) -> None:
    sc = make_scenario(VISION_GOAL, "vision-goal")
    reward = {"goal": 1.0, "ball_progress": 1.0}
    vec = make_vec(4, scenario=sc, opponent="agent", max_episode_s=1.0, frame_skip=2, reward=reward)
    opts = options(frame_skip=2, max_episode_s=1.0, reward=reward)
    obs, _ = vec.reset(seed=11)
    sessions, rngs = [], []
    for i in range(2):  # the reference: both teams acting through the single envs' engine
        session = Session(resolve_scenario(sc, None, TEAMS), TEAMS, opts)
        rng, _ = seeding.np_random(11 + 2 * i)  # match i takes sub-env 2i's seed
        session.reset(int(rng.integers(MATCH_SEEDS)))
        sessions.append(session)
        rngs.append(rng)

    def observations() -> np.ndarray:
        return np.stack([s.observe(s.layout(t), t) for s in sessions for t in TEAMS])

    assert np.array_equal(obs, observations())
    vec.action_space.seed(3)
    ends = 0
    for _ in range(60):
        action = vec.action_space.sample()
        obs, reward_, terminated, truncated, _ = vec.step(action)
        want_reward, want_end = [], []
        for i, s in enumerate(sessions):
            commands = {}
            for k, team in enumerate(TEAMS):  # each in its own frame
                commands.update(s.codecs[team].decode(action[2 * i + k]))
            out = s.step(commands)
            want_reward += [s.rewards[t].reward() for t in TEAMS]
            want_end += [out.terminated or out.truncated] * 2
            if out.terminated or out.truncated:
                s.reset(int(rngs[i].integers(MATCH_SEEDS)))
        assert np.array_equal(reward_, want_reward)
        assert np.array_equal(terminated | truncated, want_end)
        assert np.array_equal(obs, observations())
        ends += int(terminated.sum() + truncated.sum())
    assert ends >= 4
    with pytest.raises(ValueError, match="num_envs must be even"):
        make_vec(3, opponent="agent")


def test_self_play_sides_see_a_mirror_scenario_alike(mirror: Scenario) -> None:
    env = make_vec(2, scenario=mirror, opponent="agent", observation="truth")
    obs, _ = env.reset(seed=0)
    assert np.array_equal(obs[0], obs[1])  # each side in its own frame: the same picture


def test_a_nan_in_one_sub_env_is_refused_before_any_physics() -> None:
    for num_envs in (3, 9):  # row by row and the whole-batch decoding
        env = make_vec(num_envs, opponent="idle")
        env.reset(seed=0)
        action = env.action_space.sample()
        action[2, 1] = np.nan
        times = [m.world.time_s for m in env.matches]
        with pytest.raises(ValueError, match=r"sub-env 2 \(match 2, home\): .*NaN"):
            env.step(action)
        assert [m.world.time_s for m in env.matches] == times
    with pytest.raises(ValueError, match="one row per sub-env"):
        env.step(np.zeros((2, 6), dtype=np.float32))


def test_bad_options_name_the_option() -> None:
    for kwargs, name in (
        ({"frame_skip": 0}, "frame_skip"),
        ({"team": "left"}, "team"),
        ({"opponent": "nobody.such:Thing"}, "opponent"),
        ({"reward": {"speed": 1.0}}, "reward"),
        ({"render_mode": "human"}, "render_mode"),
    ):
        with pytest.raises(ValueError, match=name):
            make_vec(2, **kwargs)
    with pytest.raises(ValueError, match="num_envs"):
        MiroSotVectorEnv(0)


def test_render_tiles_each_match_frame() -> None:
    env = make_vec(3, opponent="idle", render_mode="rgb_array", render_width_px=64)
    env.reset(seed=4)
    frame = env.render()
    single = MiroSotEnv(opponent="idle", render_mode="rgb_array", render_width_px=64)
    single.reset(seed=5)  # sub-env 1
    alone = single.render()
    assert frame is not None and alone is not None
    h, w, _ = alone.shape
    assert frame.shape == (2 * h, 2 * w, 3) and frame.dtype == np.uint8
    assert np.array_equal(frame[0:h, w : 2 * w], alone)
    assert not frame[h:, w:].any()  # the fourth tile is empty
    assert tile([alone] * 4).shape == (2 * h, 2 * w, 3)


def test_gymnasium_episode_statistics_read_the_same_step_autoreset() -> None:
    env = gym.wrappers.vector.RecordEpisodeStatistics(
        make_vec(2, opponent="idle", max_episode_s=0.25)
    )
    env.reset(seed=0)
    lengths = []
    for _ in range(20):
        *_, info = env.step(env.action_space.sample())
        if "episode" in info:
            lengths += info["episode"]["l"][info["_episode"]].tolist()
    assert lengths == [15, 15]  # 0.25 s at 60 Hz, counted on the step that ended it


@pytest.mark.parametrize("size", [1, 2, 7, 64])
def test_batched_observation_equals_the_single_layout_bit_for_bit(size: int) -> None:
    cfg = kickoff_scenario().config
    ids = kickoff_scenario().robot_ids
    rng = np.random.default_rng(size)
    ball = rng.uniform(-1.5, 1.5, (size, 2))
    ball_v = rng.uniform(-6.0, 6.0, (size, 2))
    pose = rng.uniform(-4.0, 4.0, (size, len(ids), 3))
    vel = rng.uniform(-3.0, 3.0, (size, len(ids), 3))
    rotated = rng.random(size) < 0.5
    frames = rng.random(size) < 0.5
    state = FieldStateBatch(size, len(ids))
    state.fill(ALL, ball, ball_v, pose, vel, rotated)
    for team in TEAMS:
        lay = layout(cfg, ids, team)
        got = LayoutBatch(lay).observe(state, frames)
        rows = np.array([0, size - 1])
        part = LayoutBatch(lay).observe(state, frames[rows], rows)
        for b in range(size):
            alone = FieldState(len(ids))
            alone.fill(ball[b], ball_v[b], pose[b], vel[b], bool(rotated[b]))
            want = lay.observe(alone, bool(frames[b]))
            assert np.array_equal(got[b], want) and got[b].tobytes() == want.tobytes()
        assert np.array_equal(part, got[rows])


def test_whole_batch_wheels_decoding_equals_the_row_by_row() -> None:
    cfg = kickoff_scenario().config
    codec = ActionCodec("wheels", cfg, ["home1", "home2", "home3"])
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.5, 1.5, (16, 6)).astype(np.float32)
    actions[3, 2] = np.inf
    rows = codec.decode_wheels_rows(actions.astype(np.float64))
    assert rows == [codec.decode(a) for a in actions]


def test_a_failing_opponent_in_one_match_ends_the_step_naming_the_match(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from mirosot_sim.strategy.faults import StrategyError

    env = make_vec(2, opponent="default")
    env.reset(seed=3)
    assert env.batch is not None
    failing = env.batch.matches[1]

    def boom(view: object) -> object:
        raise RuntimeError("no plan")

    monkeypatch.setattr(failing.strategies["away"], "decide", boom)
    with pytest.raises(StrategyError, match="no plan") as caught:
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    assert "in match 1 of the vector env" in caught.value.__notes__
    assert env.batch.matches[0].failure is None
    env.close()
