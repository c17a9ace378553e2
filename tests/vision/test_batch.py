"""A batch of cameras and estimators equals the same slots run alone, bit for bit: different
seeds, truths, start times, dropouts, teleports (estimator resets) and activity masks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mirosot_sim.config import VisionConfig, default_config
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import robot_ids
from mirosot_sim.vision import Camera, Detections, Estimate, Estimator
from mirosot_sim.vision.batch import CameraBatch, EstimatorBatch

CONFIG = default_config()
DT = CONFIG.physics.camera_dt_s
IDS = robot_ids(3)
N = len(IDS)
TICKS = 300


def vision(**changes: object) -> VisionConfig:
    return dataclasses.replace(CONFIG.vision, **changes)  # type: ignore[arg-type]


class Truth:
    """A slot's ground truth: robots and ball moving, now and then kicked or placed elsewhere
    (``placed``: the objects a placement moved this tick, which the estimator must forget)."""

    def __init__(self, seed: int) -> None:
        self.rng = rng = np.random.default_rng(seed)
        self.t0 = float(rng.uniform(0.0, 3.0))  # its own clock: dt differs in its last bits
        self.k = 0
        self.pose = rng.uniform(-0.8, 0.8, (N, 3))
        self.velocity = rng.uniform(-1.0, 1.0, (N, 3))
        self.ball = rng.uniform(-0.5, 0.5, 2)
        self.ball_velocity = rng.uniform(-2.0, 2.0, 2)
        self.placed: list[str] = []

    def next(self) -> Snapshot:
        rng = self.rng
        self.placed = []
        if rng.random() < 0.03:  # a placement: a robot and the ball elsewhere
            row = int(rng.integers(N))
            self.pose[row] += rng.uniform(-0.3, 0.3, 3)
            self.ball = rng.uniform(-0.5, 0.5, 2)
            self.placed = [IDS[row], "ball"]
        if rng.random() < 0.05:  # a kick or a collision
            self.ball_velocity = rng.uniform(-4.0, 4.0, 2)
            self.velocity[int(rng.integers(N))] = rng.uniform(-2.0, 2.0, 3)
        self.pose += self.velocity * DT
        self.ball = self.ball + self.ball_velocity * DT
        pose = self.pose.copy()
        pose[:, 2] = (pose[:, 2] + np.pi) % (2.0 * np.pi) - np.pi
        self.k += 1
        return Snapshot(
            t_s=self.t0 + self.k * DT,
            robot_ids=IDS,
            robot_pose=pose,
            robot_velocity=self.velocity.copy(),
            wheel_speed=np.zeros((N, 2)),
            wheel_slip=np.zeros((N, 2, 2)),
            wheel_force_xy=np.zeros((N, 2, 2)),
            ball_position=self.ball.copy(),
            ball_velocity=self.ball_velocity.copy(),
        )


def assert_same(batch: Detections | Estimate | None, alone: Detections | Estimate | None) -> None:
    assert (batch is None) == (alone is None)
    if batch is None or alone is None:
        return
    assert type(batch) is type(alone)
    for field in dataclasses.fields(batch):  # type: ignore[arg-type]
        a, b = getattr(batch, field.name), getattr(alone, field.name)
        if isinstance(a, np.ndarray):
            assert a.dtype == b.dtype and a.shape == b.shape, field.name
            assert a.tobytes() == b.tobytes(), (field.name, a, b)
            assert not a.flags.writeable, field.name
        else:
            assert a == b, field.name


CASES = {
    "latency 2, few dropouts": vision(latency_frames=2, dropout_probability=0.02),
    "no latency, many dropouts": vision(latency_frames=0, dropout_probability=0.3),
    "latency 3, objects lost": vision(latency_frames=3, dropout_probability=0.9),
    "disabled": vision(enabled=False),
}


@pytest.mark.parametrize("config", CASES.values(), ids=CASES.keys())
def test_batch_equals_slots_alone(config: VisionConfig) -> None:
    size = 5
    schedule = np.random.default_rng(99)
    start = [0, 0, 7, 30, 120]  # the tick each slot's match starts at
    restart = {1: 150, 3: 200}  # and starts again (a new seed, a new truth)
    cameras, estimators = CameraBatch(config, size), EstimatorBatch(config, DT, IDS, size)
    alone: list[tuple[Camera, Estimator] | None] = [None] * size
    views: list[tuple[Camera, Estimator] | None] = [None] * size
    truths: list[Truth | None] = [None] * size
    fresh_starts = 0
    for tick in range(TICKS):
        for b in range(size):
            if tick in (start[b], restart.get(b)):
                seed = 1000 * b + tick
                truths[b] = Truth(seed)
                views[b] = (
                    cameras.renew(b, np.random.default_rng(seed)),
                    estimators.renew(b),
                )
                alone[b] = (
                    Camera(config, np.random.default_rng(seed)),
                    Estimator(config, DT, robot_ids=IDS),
                )
                fresh_starts += 1
        active = [t is not None and schedule.random() < 0.85 for t in truths]
        snapshots = [t.next() if t and active[b] else None for b, t in enumerate(truths)]
        for b, truth in enumerate(truths):
            if truth is not None and active[b] and truth.placed:
                views[b][1].reset(truth.placed)  # type: ignore[index]
                alone[b][1].reset(truth.placed)  # type: ignore[index]
        mask = None if all(active) else active
        if tick % 11 == 5 and snapshots[0] is not None:  # slot 0 stepped alone through its view
            cam, est = views[0]  # type: ignore[misc]
            frames: list[Detections | None] = [cam.observe(snapshots[0])]
            estimates: list[Estimate | None] = [est.update(frames[0])]  # type: ignore[arg-type]
            frames += cameras.observe([None, *snapshots[1:]], mask)[1:]
            rest = [None, *frames[1:]]
            estimates += estimators.update(rest if tick % 2 else list(rest), mask)[1:]
        else:
            frames = cameras.observe(snapshots, mask)
            # the camera's own list (its arrays read at once) or a plain copy (gathered)
            estimates = estimators.update(frames if tick % 3 else list(frames), mask)
        for b in range(size):
            pair = alone[b]
            snap = snapshots[b]
            if pair is None or snap is None:
                assert frames[b] is None and estimates[b] is None
                continue
            frame = pair[0].observe(snap)
            assert_same(frames[b], frame)
            assert_same(estimates[b], pair[1].update(frame))
    assert fresh_starts == size + len(restart)


def test_inactive_slots_draw_nothing_and_keep_their_state() -> None:
    config = vision(latency_frames=1, dropout_probability=0.1)
    cameras, estimators = CameraBatch(config, 3), EstimatorBatch(config, DT, IDS, 3)
    rngs = [np.random.default_rng(s) for s in range(3)]
    for b in range(3):
        cameras.renew(b, rngs[b])
        estimators.renew(b)
    truth = Truth(5)
    seen = [truth.next() for _ in range(10)]
    for snap in seen:
        estimators.update(cameras.observe([snap] * 3))
    state = [rng.bit_generator.state for rng in rngs]
    held = estimators.renew(1)  # slot 1 starts again, slot 2 sits out
    snap = truth.next()
    frames = cameras.observe([snap] * 3, [True, True, False])
    estimates = estimators.update(frames, [True, True, False])
    assert frames[2] is None and estimates[2] is None
    assert rngs[2].bit_generator.state == state[2] and rngs[0].bit_generator.state != state[0]
    later = truth.next()
    both = cameras.observe([later] * 3)
    alone = Camera(config, np.random.default_rng(2))
    for snap in seen:  # slot 2's frames continue where it stopped
        alone.observe(snap)
    assert_same(both[2], alone.observe(later))
    assert held.robot_ids == IDS


def test_bad_batch_input_is_refused() -> None:
    config = vision()
    cameras, estimators = CameraBatch(config, 2), EstimatorBatch(config, DT, IDS, 2)
    snap = Truth(1).next()
    with pytest.raises(ValueError, match="renew it first"):
        cameras.observe([snap, None])
    with pytest.raises(ValueError, match="2 values"):
        cameras.observe([snap])
    cameras.renew(0, np.random.default_rng(0))
    frame = cameras.observe([snap, None])[0]
    other = dataclasses.replace(frame, robot_ids=("home1", "home2", "away1"))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"slot 1"):
        estimators.update([frame, other])
    with pytest.raises(ValueError, match="active flags"):
        estimators.update([frame, None], [True])
    with pytest.raises(ValueError, match="at least one slot"):
        CameraBatch(config, 0)
