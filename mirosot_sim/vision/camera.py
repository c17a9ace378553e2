"""The overhead camera: what the teams' software measures of the truth (metres, radians, seconds).

A MiroSot camera exposes one frame per camera tick (``physics.camera_rate_hz``); the vision PC
finds the colour patches and delivers, ``latency_frames`` ticks later, each robot's position and
heading and the ball's position. :class:`Camera` models that from the ground-truth
:class:`~mirosot_sim.physics.snapshot.Snapshot`:

1. Gaussian noise: x and y with standard deviation ``position_noise_m``, the heading with
   ``heading_noise_rad`` (then wrapped to [-pi, pi)).
2. Dropouts: each object (every robot and the ball, independently) is missing from a frame with
   ``dropout_probability``; its ``seen`` flag is False and its values are NaN.
3. Latency: frames wait in a ring buffer of ``latency_frames + 1`` slots and are delivered that many
   ticks after their exposure. Before the first frame is due (the first ``latency_frames`` calls),
   the camera delivers the *first* frame again, with its own exposure stamp: an estimator sees a
   repeated stamp and only predicts. Delivering something from the start means a strategy always
   has an estimate, and at kick-off the robots stand still, so the first frame is the truth.

Random draws: every call with vision enabled draws, in this order, ``3 N + 2`` standard normals
(robot x, y, heading row by row, then ball x, y) and ``N + 1`` uniforms (robots, then the ball),
whatever is dropped, so a run is a pure function of the seed. ``enabled=False`` draws nothing and
gives a perfect, immediate measurement that also carries the true velocities (a real camera cannot
measure those; it is what makes a disabled vision equal to the truth).

Cost: ``observe`` runs at every tick on a handful of objects, so it is written for few numpy calls,
and a camera is one slot of a :class:`~mirosot_sim.vision.batch.CameraBatch` that makes those calls
once for many matches: the normals are scaled in place into the frames' one buffer (the robot poses
and the ball position are read-only views of it), and the NaN masking only runs when something
was dropped.

Call :meth:`Camera.observe` exactly once per camera tick, after the physics substeps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeVar

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import FloatArray, Snapshot
from mirosot_sim.records import record_maker

if TYPE_CHECKING:
    from mirosot_sim.vision.batch import CameraBatch

BoolArray = npt.NDArray[np.bool_]

TAU = 2.0 * math.pi
# The same constants as 0-d arrays: a ufunc takes them faster than Python floats, same results.
_PI_ARRAY = np.array(math.pi)
_TAU_ARRAY = np.array(TAU)


def wrap_angles(angle: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """Angles (rad) wrapped to [-pi, pi), element-wise (numpy twin of ``geometry.wrap_angle``).

    ``out``: a float64 array to write the result to (``angle`` itself wraps in place); the same
    operations either way, so the results are identical.
    """
    if out is None:
        return np.asarray((angle + math.pi) % TAU - math.pi, dtype=np.float64)
    if out is angle:  # in place (the usual call): the operators are cheaper calls than out=
        out += _PI_ARRAY
        out %= _TAU_ARRAY
        out -= _PI_ARRAY
        return out
    np.add(angle, _PI_ARRAY, out=out)
    np.remainder(out, _TAU_ARRAY, out=out)
    np.subtract(out, _PI_ARRAY, out=out)
    return out


ArrayT = TypeVar("ArrayT", bound=np.ndarray)


def frozen(array: ArrayT) -> ArrayT:
    """The array, made read-only (estimates and frames are shared by both teams), for chaining."""
    array.setflags(write=False)
    return array


@dataclass(frozen=True, slots=True)
class Detections:
    """One delivered camera frame (field frame, SI units).

    t_s: simulated time at which the frame reaches the software (the time of the ``observe`` call)
    exposure_t_s: simulated time at which the frame was exposed (``t_s`` minus the latency, except
        for the repeated first frame at the start)
    robot_ids: the snapshot's robot order
    robot_pose: (N, 3) measured x, y (m) and heading (rad, in [-pi, pi)); NaN where not seen
    robot_seen: (N,) bool, False where the robot was dropped from this frame
    ball_position: (2,) measured x, y (m); NaN when not seen
    ball_seen: whether the ball was detected
    robot_velocity, ball_velocity: the true (N, 3) and (2,) velocities, only when vision is
        disabled (perfect measurement); None from a real camera model
    """

    t_s: float
    exposure_t_s: float
    robot_ids: tuple[str, ...]
    robot_pose: FloatArray
    robot_seen: BoolArray
    ball_position: FloatArray
    ball_seen: bool
    robot_velocity: FloatArray | None = None
    ball_velocity: FloatArray | None = None

    @property
    def latency_s(self) -> float:
        """Delivery time minus exposure time (s)."""
        return self.t_s - self.exposure_t_s


#: Detections(...) without its frozen __init__ (the camera's values need no checks).
new_detections = record_maker(Detections)


def perfect_detections(snapshot: Snapshot) -> Detections:
    """The frame of a disabled vision: the truth, delivered at once, with the true velocities."""
    n = len(snapshot.robot_ids)
    return Detections(
        t_s=snapshot.t_s,
        exposure_t_s=snapshot.t_s,
        robot_ids=snapshot.robot_ids,
        robot_pose=frozen(snapshot.robot_pose.copy()),
        robot_seen=frozen(np.ones(n, dtype=bool)),
        ball_position=frozen(snapshot.ball_position.copy()),
        ball_seen=True,
        robot_velocity=frozen(snapshot.robot_velocity.copy()),
        ball_velocity=frozen(snapshot.ball_velocity.copy()),
    )


class Camera:
    """Noise, dropouts and latency between the truth and the teams' software (see module doc).

    One slot of a :class:`~mirosot_sim.vision.batch.CameraBatch`: built alone, a batch of one;
    ``CameraBatch.renew`` gives the camera of a slot of a larger batch.
    """

    __slots__ = ("_batch", "_slot")

    def __init__(self, config: VisionConfig, rng: np.random.Generator) -> None:
        from mirosot_sim.vision.batch import CameraBatch

        batch = CameraBatch(config, 1)
        batch.renew(0, rng)
        self._batch, self._slot = batch, 0

    @classmethod
    def of_slot(cls, batch: CameraBatch, slot: int) -> Camera:
        """The camera of ``batch``'s slot ``slot`` (what ``CameraBatch.renew`` returns)."""
        camera = cls.__new__(cls)
        camera._attach(batch, slot)
        return camera

    def _attach(self, batch: CameraBatch, slot: int) -> None:
        self._batch, self._slot = batch, slot

    @property
    def config(self) -> VisionConfig:
        return self._batch.config

    def observe(self, snapshot: Snapshot) -> Detections:
        """Expose a frame of ``snapshot`` and deliver the one that is due now (this slot alone
        when the batch has others)."""
        batch = self._batch
        if batch.size == 1:
            detections = batch.observe((snapshot,))[0]
        else:
            snapshots: list[Snapshot | None] = [None] * batch.size
            snapshots[self._slot] = snapshot
            detections = batch.observe(snapshots)[self._slot]
        assert detections is not None
        return detections
