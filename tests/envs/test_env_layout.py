"""The observation vector cut from the env's state: the documented entries, scales, signs and
clip, a fresh array each time, and the state's own order (``robot_entries``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.envs.actions import ActionCodec
from mirosot_sim.envs.layout import BALL_SIZE, ROBOT_SIZE, FieldState, labels, layout, robot_entries

IDS = ("home1", "home2", "away1", "away2")


def state() -> FieldState:
    s = FieldState(len(IDS))
    pose = np.array([[0.1, 0.2, 0.5], [-0.3, 0.4, -2.0], [2.0, -0.65, math.pi / 2], [0, 0, 0]])
    velocity = np.array([[1.0, -0.5, 3.0], [0.0, 0.0, -7.0], [0.25, 5.0, 0.0], [0, 0, 100.0]])
    s.fill(np.array([0.425, -0.325]), np.array([2.5, -10.0]), pose, velocity)
    return s


def test_entries_are_the_documented_layout_scaled_and_clipped() -> None:
    cfg = default_config()
    lay = layout(cfg, IDS, "home", first="home2")
    obs = lay.observe(state(), True)
    names = labels(IDS, lay.rows.tolist())
    got = dict(zip(names, obs.tolist(), strict=True))
    assert obs.dtype == np.float32 and obs.shape == (BALL_SIZE + ROBOT_SIZE * len(IDS),)
    assert names[BALL_SIZE] == "home2.x" and names[BALL_SIZE + ROBOT_SIZE] == "home1.x"
    half_x = 0.5 * cfg.field.length_m + cfg.field.goal_depth_m  # 0.85 m
    assert got["ball.x"] == np.float32(0.425 / half_x) == np.float32(0.5)
    assert got["ball.y"] == np.float32(-0.5)  # -0.325 / 0.65
    assert got["ball.vx"] == np.float32(0.5) and got["ball.vy"] == -1.0  # 2.5 / 5; clipped
    assert got["home1.sin_theta"] == np.float32(math.sin(0.5))
    assert got["home2.cos_theta"] == np.float32(math.cos(-2.0))
    assert got["away1.x"] == 1.0  # 2.0 / 0.85, clipped
    assert got["away1.vy"] == 1.0 and got["away1.vx"] == np.float32(0.1)  # 0.25 / 2.5
    spin = 2.0 * cfg.robot.max_wheel_speed_mps / cfg.robot.wheel_track_m  # 75.8 rad/s
    assert got["home1.omega"] == np.float32(3.0 / spin)
    assert got["away2.omega"] == 1.0  # 100 rad/s, clipped
    assert float(np.abs(obs).max()) == 1.0


def test_the_away_frame_negates_all_but_turn_rates() -> None:
    cfg = default_config()
    s = state()
    home = layout(cfg, IDS, "away").observe(s, True)
    away = layout(cfg, IDS, "away").observe(s, False)
    names = labels(IDS, layout(cfg, IDS, "away").rows.tolist())
    for name, a, b in zip(names, home.tolist(), away.tolist(), strict=True):
        assert b == (a if name.endswith("omega") else -a), name


def test_a_rotated_fill_is_the_field_frame_again() -> None:
    """An estimate in the away frame is turned back: the same vector as the field frame's."""
    pose = np.array([[0.1, 0.2, 0.5], [-0.3, 0.4, -2.0]])
    velocity = np.array([[1.0, -0.5, 3.0], [0.0, 0.25, -7.0]])
    field, rotated = FieldState(2), FieldState(2)
    field.fill(np.array([0.4, -0.3]), np.array([1.5, -1.0]), pose, velocity)
    turned = pose.copy()
    turned[:, :2] *= -1.0
    turned[:, 2] += math.pi
    rotated.fill(
        np.array([-0.4, 0.3]),
        np.array([-1.5, 1.0]),
        turned,
        velocity * np.array([-1.0, -1.0, 1.0]),
        rotated=True,
    )
    lay = layout(default_config(), ("home1", "away1"), "home")
    np.testing.assert_allclose(lay.observe(rotated, True), lay.observe(field, True), atol=1e-7)
    assert lay.observe(field, True)[BALL_SIZE + 2] == np.float32(math.sin(0.5))


def test_each_observation_is_a_fresh_array() -> None:
    lay = layout(default_config(), IDS, "home")
    s = state()
    first = lay.observe(s, True)
    kept = first.copy()
    first[:] = 7.0
    second = lay.observe(s, True)
    assert second.tolist() == kept.tolist() and second is not first
    assert not np.shares_memory(second, s.vector)


def test_robot_entries_point_at_each_robots_values() -> None:
    s = state()
    x, y, sin, cos, vx, vy, omega = (s.vector[i] for i in robot_entries(len(IDS), 1))
    assert (x, y, vx, vy, omega) == (-0.3, 0.4, 0.0, 0.0, -7.0)
    assert (sin, cos) == (math.sin(-2.0), math.cos(-2.0))


def test_actions_of_any_float_form_decode_alike_and_nan_is_refused() -> None:
    cfg = default_config()
    codec = ActionCodec("wheels", cfg, ("home1", "home2"))
    w = cfg.robot.max_wheel_speed_mps  # 2.5 m/s
    given = [0.5, -2.0, 1.0, -0.25]
    forms = (
        np.array(given, dtype=np.float32),
        np.array(given),
        given,
        np.array([given]),  # (1, 4): flattened
        np.array(given, dtype=np.float16),
    )
    decoded = [codec.decode(f) for f in forms]
    assert all(d == decoded[0] for d in decoded)
    home1, home2 = decoded[0]["home1"], decoded[0]["home2"]
    assert (home1.left_mps, home1.right_mps) == (0.5 * w, -w)  # -2 clipped to -1
    assert (home2.left_mps, home2.right_mps) == (w, -0.25 * w)
    for bad in (np.array([0.5, np.nan, 0.0, 0.0], dtype=np.float32), [0.0, 0.0, 0.0, math.nan]):
        with pytest.raises(ValueError, match="NaN"):
            codec.decode(bad)
    with pytest.raises(ValueError, match="4 entries, got 3"):
        codec.decode(np.zeros(3, dtype=np.float32))
