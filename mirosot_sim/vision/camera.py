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

Cost: ``observe`` runs at every tick on a handful of objects, so it is written for few numpy calls:
the normals are scaled in place into the frame's one buffer (the robot poses and the ball position
are read-only views of it), and the NaN masking only runs when something was dropped.

Call :meth:`Camera.observe` exactly once per camera tick, after the physics substeps.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import FloatArray, Snapshot
from mirosot_sim.records import record_maker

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


#: An exposed frame waiting in the latency buffer: exposure time, robot poses, robot seen flags,
#: ball position, ball seen (read-only arrays).
_Frame = tuple[float, FloatArray, BoolArray, FloatArray, bool]

#: Detections(...) without its frozen __init__ (the camera's values need no checks).
_new_detections = record_maker(Detections)


class Camera:
    """Noise, dropouts and latency between the truth and the teams' software (see module doc)."""

    def __init__(self, config: VisionConfig, rng: np.random.Generator) -> None:
        self._config = config
        self._rng = rng
        self._buffer: deque[_Frame] = deque(maxlen=config.latency_frames + 1)
        self._noise_scale = np.empty(0)  # per draw: x, y, heading of each robot, then ball x, y
        self._dropout_probability = np.array(config.dropout_probability)  # 0-d: a faster ufunc

    @property
    def config(self) -> VisionConfig:
        return self._config

    def observe(self, snapshot: Snapshot) -> Detections:
        """Expose a frame of ``snapshot`` and deliver the one that is due now."""
        if not self._config.enabled:
            return self._perfect(snapshot)
        n = len(snapshot.robot_ids)
        measured = self._rng.standard_normal(3 * n + 2)  # becomes the frame: poses row by row, ball
        uniform = self._rng.random(n + 1)
        if self._noise_scale.shape[0] != 3 * n + 2:
            self._noise_scale = self._noise_scale_for(n)
        measured *= self._noise_scale
        pose = measured[: 3 * n].reshape(n, 3)
        ball = measured[3 * n :]
        pose += snapshot.robot_pose
        ball += snapshot.ball_position
        heading = measured[2 : 3 * n : 3]
        wrap_angles(heading, out=heading)
        seen = uniform >= self._dropout_probability
        ball_seen = True
        if np.count_nonzero(seen) <= n:  # something was dropped
            pose[~seen[:n]] = np.nan
            if not seen[n]:
                ball[:] = np.nan
                ball_seen = False
        # the frame: read-only views of the one buffer (nothing else holds it)
        pose.setflags(write=False)
        ball.setflags(write=False)
        seen.setflags(write=False)
        self._buffer.append((snapshot.t_s, pose, seen[:n], ball, ball_seen))
        exposure_t_s, due_pose, due_seen, due_ball, due_ball_seen = self._buffer[0]
        return _new_detections(  # latency_frames ticks old once the buffer is full, else the first
            snapshot.t_s,
            exposure_t_s,
            snapshot.robot_ids,
            due_pose,
            due_seen,
            due_ball,
            due_ball_seen,
            None,
            None,
        )

    def _noise_scale_for(self, n: int) -> FloatArray:
        """Standard deviations of the ``3 n + 2`` normal draws (m, m, rad per robot; m, m)."""
        position, heading = self._config.position_noise_m, self._config.heading_noise_rad
        return np.append(np.tile([position, position, heading], n), [position, position])

    @staticmethod
    def _perfect(snapshot: Snapshot) -> Detections:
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
