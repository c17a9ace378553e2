"""Camera model and estimator: noise, latency compensation, dropouts, resets, mirroring."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mirosot_sim.config import VisionConfig, default_config
from mirosot_sim.geometry import mirrored_robot
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import robot_ids
from mirosot_sim.vision import Camera, Detections, Estimate, Estimator, wrap_angles
from mirosot_sim.vision.batch import EstimatorBatch
from mirosot_sim.vision.estimate import mirrored_ball

ROBOT_IDS = robot_ids(3)

CONFIG = default_config()
DT = CONFIG.physics.camera_dt_s  # 1/60 s
N = len(ROBOT_IDS)
SIGMA_P = CONFIG.vision.position_noise_m  # 1 mm
SIGMA_H = CONFIG.vision.heading_noise_rad  # 1 degree
START = np.array([[-0.5 + 0.2 * i, -0.4 + 0.1 * i, -3.0 + 1.0 * i] for i in range(N)])
SETTLE = 60  # frames left out of the statistics while the filters converge


def vision(**changes: object) -> VisionConfig:
    return dataclasses.replace(CONFIG.vision, **changes)  # type: ignore[arg-type]


def snapshot(
    t: float,
    velocity: tuple[float, float, float] = (1.0, 0.3, 2.0),
    ball_velocity: tuple[float, float] = (0.5, -0.2),
    start: np.ndarray = START,
) -> Snapshot:
    """Every robot moving at a constant (vx, vy, omega) from ``start``; the ball likewise."""
    v = np.tile(np.asarray(velocity, dtype=float), (N, 1))
    pose = start + v * t
    pose[:, 2] = wrap_angles(pose[:, 2])
    bv = np.asarray(ball_velocity, dtype=float)
    return Snapshot(
        t_s=t,
        robot_ids=ROBOT_IDS,
        robot_pose=pose,
        robot_velocity=v,
        wheel_speed=np.zeros((N, 2)),
        wheel_slip=np.zeros((N, 2, 2)),
        wheel_force_xy=np.zeros((N, 2, 2)),
        ball_position=np.array([0.1, 0.2]) + bv * t,
        ball_velocity=bv,
    )


def run(
    config: VisionConfig, frames: int, seed: int = 7, **motion: object
) -> list[tuple[Snapshot, Detections, Estimate]]:
    camera = Camera(config, np.random.default_rng(seed))
    estimator = Estimator(config, DT)
    out = []
    for k in range(frames):
        truth = snapshot(k * DT, **motion)  # type: ignore[arg-type]
        detections = camera.observe(truth)
        out.append((truth, detections, estimator.update(detections)))
    return out


def errors(history: list[tuple[Snapshot, Detections, Estimate]]) -> dict[str, np.ndarray]:
    h = history[SETTLE:]
    return {
        "position": np.array([e.robot_pose[:, :2] - s.robot_pose[:, :2] for s, _, e in h]),
        "heading": np.array(
            [wrap_angles(e.robot_pose[:, 2] - s.robot_pose[:, 2]) for s, _, e in h]
        ),
        "velocity": np.array([e.robot_velocity - s.robot_velocity for s, _, e in h]),
        "ball": np.array([e.ball_position - s.ball_position for s, _, e in h]),
    }


# --- camera ---------------------------------------------------------------------------------


def test_camera_noise_and_dropout_statistics() -> None:
    config = vision(latency_frames=0, dropout_probability=0.1)
    camera = Camera(config, np.random.default_rng(1))
    frames = [camera.observe(snapshot(k * DT)) for k in range(2000)]
    truth = [snapshot(k * DT) for k in range(2000)]
    dx = np.concatenate(
        [
            (f.robot_pose - s.robot_pose)[f.robot_seen, :2].ravel()
            for f, s in zip(frames, truth, strict=True)
        ]
    )
    dh = np.concatenate(
        [
            wrap_angles((f.robot_pose - s.robot_pose)[f.robot_seen, 2])
            for f, s in zip(frames, truth, strict=True)
        ]
    )
    assert abs(dx.std() / SIGMA_P - 1.0) < 0.03
    assert abs(dh.std() / SIGMA_H - 1.0) < 0.05
    seen = np.array([np.append(f.robot_seen, f.ball_seen) for f in frames])
    assert abs((~seen).mean() - 0.1) < 0.01
    unseen_poses = np.concatenate([f.robot_pose[~f.robot_seen] for f in frames])
    assert np.isnan(unseen_poses).all()
    assert all(np.isnan(f.ball_position).all() for f in frames if not f.ball_seen)
    assert all(-math.pi <= h < math.pi for f in frames for h in f.robot_pose[f.robot_seen, 2])


def test_camera_latency_repeats_the_first_frame_until_due() -> None:
    camera = Camera(vision(latency_frames=2), np.random.default_rng(0))
    delivered = [camera.observe(snapshot(k * DT)) for k in range(6)]
    assert [round(d.exposure_t_s / DT) for d in delivered] == [0, 0, 0, 1, 2, 3]
    assert [round(d.t_s / DT) for d in delivered] == [0, 1, 2, 3, 4, 5]
    assert delivered[3].latency_s == pytest.approx(2 * DT)
    np.testing.assert_array_equal(delivered[0].robot_pose, delivered[2].robot_pose)


def test_disabled_camera_is_perfect_and_draws_nothing() -> None:
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    camera = Camera(vision(enabled=False), rng)
    truth = snapshot(0.4)
    frame = camera.observe(truth)
    assert rng.bit_generator.state == state
    assert frame.exposure_t_s == frame.t_s == truth.t_s
    np.testing.assert_array_equal(frame.robot_pose, truth.robot_pose)
    assert frame.robot_seen.all() and frame.ball_seen


# --- estimator ------------------------------------------------------------------------------


def test_filter_beats_the_raw_noise_at_constant_velocity() -> None:
    """No latency: 540 frames of six robots at (1.0, 0.3) m/s turning at 2 rad/s."""
    history = run(vision(latency_frames=0, dropout_probability=0.0), 600)
    err = errors(history)
    raw = np.array([d.robot_pose[:, :2] - s.robot_pose[:, :2] for s, d, _ in history[SETTLE:]])
    assert raw.std() == pytest.approx(SIGMA_P, rel=0.05)
    assert err["position"].std() < 0.9 * SIGMA_P  # measured 0.82 sigma
    assert err["heading"].std() < 0.9 * SIGMA_H  # measured 0.76 sigma
    speed = err["velocity"][..., :2]
    assert np.sqrt((speed**2).mean()) < 0.05  # m/s; measured 0.033
    assert np.abs(speed.mean(axis=(0, 1))).max() < 0.005  # m/s, no bias
    assert np.sqrt((err["velocity"][..., 2] ** 2).mean()) < 0.6  # rad/s; measured 0.44
    assert np.abs(err["position"].mean(axis=(0, 1))).max() < 2e-4  # m


def test_latency_is_compensated() -> None:
    """1 m/s with 2 frames of latency: the raw frames lag 33 mm, the estimate does not."""
    history = run(vision(latency_frames=2, dropout_probability=0.0), 400, velocity=(1.0, 0.0, 0.0))
    lag = np.array([s.robot_pose[:, 0] - d.robot_pose[:, 0] for s, d, _ in history[SETTLE:]])
    assert lag.mean() == pytest.approx(2 * DT * 1.0, abs=5e-4)  # 33.3 mm
    err = errors(history)["position"]
    assert np.abs(err.mean(axis=(0, 1))).max() < 1e-3  # m, well under 33 mm
    assert np.abs(err).max() < 8e-3
    assert err.std() < 2.2 * SIGMA_P  # predicting 33 ms ahead amplifies noise: measured 1.8 sigma


def test_dropouts_are_coasted() -> None:
    config = vision(latency_frames=2, dropout_probability=0.3)
    history = run(config, 600, velocity=(0.8, -0.5, 1.0))
    assert all(e.robot_tracked.all() and e.ball_tracked for _, _, e in history[SETTLE:])
    err = errors(history)["position"]
    unseen = np.array([~d.robot_seen for _, d, _ in history[SETTLE:]])
    assert unseen.mean() == pytest.approx(0.3, abs=0.03)
    norm = np.linalg.norm(err, axis=2)
    # measured: 3.1 mm mean, 11 mm worst (runs of drops) coasting; 2.3 mm mean when seen; holding
    # the last estimate instead would be off by 16 mm after a single lost frame at 0.94 m/s
    assert norm[unseen].mean() < 4e-3
    assert norm[unseen].max() < 15e-3
    assert norm[~unseen].mean() < 3e-3


def frame(
    k: int,
    robot_pose: np.ndarray,
    seen: np.ndarray,
    ball: np.ndarray | None = None,
) -> Detections:
    """A hand-made zero-latency frame at tick k."""
    return Detections(
        t_s=k * DT,
        exposure_t_s=k * DT,
        robot_ids=ROBOT_IDS,
        robot_pose=np.where(seen[:, None], robot_pose, np.nan),
        robot_seen=seen,
        ball_position=np.zeros(2) if ball is None else ball,
        ball_seen=True,
    )


def test_long_loss_holds_then_reinitialises() -> None:
    estimator = Estimator(vision(), DT)
    everyone = np.ones(N, dtype=bool)
    hidden = everyone.copy()
    hidden[0] = False
    pose = START.copy()
    for k in range(40):  # home1 drives at 1 m/s along x, measured without noise
        pose[0, 0] = -0.5 + k * DT
        est = estimator.update(frame(k, pose, everyone))
    assert est.robot_velocity[0, 0] == pytest.approx(1.0, abs=0.01)
    coast = []
    for k in range(40, 80):  # unseen for 40 frames (the coasting limit is 0.5 s = 30 frames)
        est = estimator.update(frame(k, pose, hidden))
        coast.append(est)
    assert coast[29].robot_tracked[0] and coast[29].pose_of("home1").x == pytest.approx(
        -0.5 + 69 * DT, abs=2e-3
    )
    lost = coast[-1]
    assert not lost.robot_tracked[0] and lost.robot_tracked[1:].all()
    assert lost.velocity_of("home1") == (0.0, 0.0, 0.0)
    assert lost.pose_of("home1").x == coast[-2].pose_of("home1").x  # held still
    pose[0] = (0.3, 0.2, 1.0)  # found again elsewhere: adopted at once, at rest
    est = estimator.update(frame(80, pose, everyone))
    assert est.robot_tracked[0]
    np.testing.assert_array_equal(est.robot_pose[0], pose[0])
    np.testing.assert_array_equal(est.robot_velocity[0], np.zeros(3))


def test_teleport_resets_and_reset_api_adopts_small_moves() -> None:
    estimator = Estimator(vision(), DT)
    everyone = np.ones(N, dtype=bool)
    pose = START.copy()
    for k in range(30):
        estimator.update(frame(k, pose, everyone))
    pose[1, :2] += (0.2, -0.1)  # the referee moves home2 by 22 cm: beyond the 5 cm threshold
    est = estimator.update(frame(30, pose, everyone))
    np.testing.assert_array_equal(est.robot_pose[1], pose[1])
    assert np.abs(est.robot_velocity[1]).max() == 0.0
    pose[2, :2] += (0.02, 0.0)  # a 2 cm placement looks like motion unless the loop says so
    estimator.reset(["home3", "ball"])
    est = estimator.update(frame(31, pose, everyone, ball=np.array([0.01, 0.0])))
    np.testing.assert_array_equal(est.robot_pose[2], pose[2])
    np.testing.assert_array_equal(est.ball_position, [0.01, 0.0])
    assert np.abs(est.robot_velocity[2]).max() == 0.0


def test_kicked_ball_velocity_is_picked_up_within_a_frame() -> None:
    """Ball at rest, then 3 m/s: the manoeuvre gate reopens the velocity variance."""
    config = vision(latency_frames=0, dropout_probability=0.0)
    camera = Camera(config, np.random.default_rng(3))
    estimator = Estimator(config, DT)
    kick = 60
    speeds = []
    for k in range(kick + 6):
        moving = max(0, k - kick) * DT
        truth = dataclasses.replace(
            snapshot(k * DT, velocity=(0.0, 0.0, 0.0), ball_velocity=(0.0, 0.0)),
            ball_position=np.array([3.0 * moving, 0.0]),
            ball_velocity=np.array([3.0 if k >= kick else 0.0, 0.0]),
        )
        speeds.append(estimator.update(camera.observe(truth)).ball_velocity[0])
    assert abs(speeds[kick - 1]) < 0.2
    assert speeds[kick + 1] == pytest.approx(3.0, abs=0.2)  # first frame showing the motion
    assert speeds[kick + 3] == pytest.approx(3.0, abs=0.15)


def test_same_seed_same_estimates_other_seed_different() -> None:
    def trace(seed: int) -> np.ndarray:
        history = run(vision(), 120, seed=seed)
        return np.array(
            [np.concatenate([e.robot_pose.ravel(), e.ball_velocity]) for _, _, e in history]
        )

    first, again, other = trace(11), trace(11), trace(12)
    np.testing.assert_array_equal(first, again)
    assert np.abs(first - other).max() > 1e-4


def test_disabled_vision_is_the_truth_exactly() -> None:
    config = vision(enabled=False)
    camera = Camera(config, np.random.default_rng(0))
    estimator = Estimator(config, DT)
    for k in range(5):
        truth = snapshot(k * 0.37)
        est = estimator.update(camera.observe(truth))
        assert est.t_s == truth.t_s
        np.testing.assert_array_equal(est.robot_pose, truth.robot_pose)
        np.testing.assert_array_equal(est.robot_velocity, truth.robot_velocity)
        np.testing.assert_array_equal(est.ball_position, truth.ball_position)
        np.testing.assert_array_equal(est.ball_velocity, truth.ball_velocity)
        assert est.robot_tracked.all() and est.ball_tracked


def test_away_view_is_the_exact_mirror() -> None:
    _, _, home = run(vision(), 90)[-1]
    away = home.for_team("away")
    assert home.for_team("home") is home and away.for_team("away") is away
    assert away.frame == "away" and away.robot_ids == home.robot_ids
    np.testing.assert_array_equal(away.robot_pose[:, :2], -home.robot_pose[:, :2])
    np.testing.assert_array_equal(away.robot_velocity[:, :2], -home.robot_velocity[:, :2])
    np.testing.assert_array_equal(away.robot_velocity[:, 2], home.robot_velocity[:, 2])
    np.testing.assert_array_equal(away.ball_position, -home.ball_position)
    np.testing.assert_array_equal(away.ball_velocity, -home.ball_velocity)
    for robot_id in ROBOT_IDS:
        mirrored = home.pose_of(robot_id).mirrored()
        seen = away.pose_of(robot_id)
        assert (seen.x, seen.y) == (mirrored.x, mirrored.y)
        assert abs(wrap_angles(np.array(seen.theta - mirrored.theta))) < 1e-12
    back = away.for_team("home")
    np.testing.assert_array_equal(back.robot_pose[:, :2], home.robot_pose[:, :2])
    np.testing.assert_allclose(back.robot_pose[:, 2], home.robot_pose[:, 2], atol=1e-12)
    assert home.indices_of("away") == away.indices_of("away") == (3, 4, 5)
    assert not away.robot_pose.flags.writeable


def test_away_view_is_the_mirror_of_each_robot_to_the_bit() -> None:
    """``for_team`` is built on the one mirror the match's views use (``mirrored_robot``,
    ``mirrored_ball``): the same floats, headings wrapped the same way."""
    _, _, home = run(vision(), 90)[-1]
    away = home.for_team("away")
    for k, rid in enumerate(home.robot_ids):
        x, y, theta = home.robot_pose[k].tolist()
        vx, vy, omega = home.robot_velocity[k].tolist()
        row = mirrored_robot(rid, x, y, theta, vx, vy, omega)
        assert (rid, *away.robot_pose[k].tolist(), *away.robot_velocity[k].tolist()) == row
        assert -math.pi <= row[3] < math.pi
    position, velocity = mirrored_ball(home.ball_position, home.ball_velocity)
    assert away.ball_position.tolist() == position.tolist() == (-home.ball_position).tolist()
    assert away.ball_velocity.tolist() == velocity.tolist()
    assert not position.flags.writeable and not velocity.flags.writeable
    # a heading of exactly 0 turns to -pi, the bottom of [-pi, pi)
    assert mirrored_robot("home1", 0.5, -0.25, 0.0, 1.0, 0.0, 2.0) == (
        "home1",
        -0.5,
        0.25,
        -math.pi,
        -1.0,
        -0.0,
        2.0,
    )


def test_estimate_rejects_unknown_frames() -> None:
    _, _, est = run(vision(), 2)[-1]
    with pytest.raises(ValueError, match="team"):
        est.for_team("visitors")


# --- cost-driven structure: fast path, draw order, read-only frames ---------------------------


def test_fast_path_equals_general_path() -> None:
    """Dropouts, a kick, teleports and resets: bit-identical estimates with the fast path off."""
    config = vision(latency_frames=2, dropout_probability=0.2)
    camera = Camera(config, np.random.default_rng(4))
    fast_bank, general_bank = (EstimatorBatch(config, DT, ROBOT_IDS, 1) for _ in range(2))
    general_bank._fast_path = False
    fast, general = fast_bank.renew(0), general_bank.renew(0)
    taken = 0
    original = fast_bank._correct_tracked

    def counting(*args: object) -> bool:
        nonlocal taken
        done = original(*args)  # type: ignore[arg-type]
        taken += done
        return done

    fast_bank._correct_tracked = counting  # type: ignore[method-assign, assignment]
    for k in range(400):
        truth = snapshot(k * DT)
        if k >= 200:  # the ball kicked to 3 m/s, home2 placed 20 cm away at k = 300
            truth = dataclasses.replace(
                truth, ball_position=truth.ball_position + 3.0 * (k - 200) * DT
            )
        if k >= 300:
            truth.robot_pose[1, :2] += (0.2, 0.0)
        detections = camera.observe(truth)
        if k == 350:
            fast.reset(["home3", "ball"])
            general.reset(["home3", "ball"])
        a, b = fast.update(detections), general.update(detections)
        for name in ("robot_pose", "robot_velocity", "ball_position", "ball_velocity"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        np.testing.assert_array_equal(a.robot_tracked, b.robot_tracked)
        assert a.ball_tracked == b.ball_tracked and a.t_s == b.t_s
        assert not a.robot_pose.flags.writeable and not a.ball_velocity.flags.writeable
    assert 300 < taken < 400  # the fast path took most frames, the general one the rest


def test_camera_draw_order_and_read_only_frames() -> None:
    """Per call: 3 N + 2 normals, then N + 1 uniforms; the delivered arrays are read-only."""
    config = vision(latency_frames=0, dropout_probability=0.3)
    camera = Camera(config, np.random.default_rng(8))
    reference = np.random.default_rng(8)
    truth = snapshot(0.5)
    for _ in range(20):
        frame = camera.observe(truth)
        normal = reference.standard_normal(3 * N + 2)
        seen = reference.random(N + 1) >= config.dropout_probability
        pose = truth.robot_pose + normal[: 3 * N].reshape(N, 3) * [SIGMA_P, SIGMA_P, SIGMA_H]
        pose[:, 2] = wrap_angles(pose[:, 2])
        pose[~seen[:N]] = np.nan
        np.testing.assert_array_equal(frame.robot_pose, pose)
        np.testing.assert_array_equal(frame.robot_seen, seen[:N])
        assert frame.ball_seen == seen[N]
        ball = truth.ball_position + normal[3 * N :] * SIGMA_P if seen[N] else np.full(2, np.nan)
        np.testing.assert_array_equal(frame.ball_position, ball)
        for array in (frame.robot_pose, frame.robot_seen, frame.ball_position):
            assert not array.flags.writeable


def test_wrap_angles_in_place_is_identical() -> None:
    angles = np.linspace(-20.0, 20.0, 1001)
    expected = wrap_angles(angles)
    out = angles.copy()
    assert wrap_angles(out, out=out) is out
    np.testing.assert_array_equal(out, expected)
    assert ((-math.pi <= out) & (out < math.pi)).all()
