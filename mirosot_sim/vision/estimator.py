"""State estimation from camera frames: a bank of constant-velocity Kalman filters (SI units).

Every robot's x, y and heading and the ball's x, y is one *channel*: a 1-D constant-velocity
Kalman filter with state (value, rate), a white-noise-acceleration process model and a measurement
of the value. The channels are independent (x and y noise are independent and isotropic), so the
whole bank of ``3 N + 2`` channels is filtered with element-wise numpy operations on flat arrays,
with no per-object Python loop. Channel layout: the camera's frame, ``[x, y, heading of each
robot, then x, y of the ball]`` (every third channel from 0 an object's x, from 1 its y, from 2 a
robot's heading).

One :meth:`Estimator.update` per camera tick:

1. Predict the bank from the previous frame's exposure time to this frame's exposure time
   (F = [[1, dt], [0, 1]], Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]).
2. Innovations of the seen objects (headings wrapped). Per object, one of:
   - not tracked yet, lost (unseen for longer than ``max_coast_s``), or teleported (a position
     jump above ``*_teleport_m``, the referee placing robots and ball; a heading jump above
     ``heading_reset_rad``): re-initialise at the measurement, rate zero with a wide prior;
   - manoeuvre (an innovation beyond ``maneuver_gate_sigmas`` standard deviations, e.g. a kick or
     a collision): open the rate variance by (innovation / dt)^2 before the correction, so the
     filter follows a velocity step within a frame or two instead of lagging for many;
   - otherwise the standard Kalman correction.
   Objects not seen in this frame are coasted (prediction only).
3. The output is predicted forward from the exposure time to the delivery time (the camera
   latency), so strategies act on where things are *now*.

A frame whose exposure stamp is not newer than the last one (the camera repeats its first frame
until the latency buffer fills) only re-runs step 3. With ``VisionConfig.enabled`` False the
camera's perfect detections pass through and the estimate is the truth exactly.

Cost: ``update`` runs at every tick on about 20 channels, where the price is the number of numpy
calls, not the arithmetic (and a broadcast ufunc costs more than two 1-D ones). So the filter is
one buffer of segments (value, p01, p00, lagged value, rate, p11, scratch), each (slots, channels)
in the :class:`~mirosot_sim.vision.batch.EstimatorBatch` that an estimator is a slot of (the
arithmetic of many matches in the same calls), updated in place, neighbours in one operation where
they can be; the innovations are computed straight from the frame's arrays (its layout is the
filter's), the estimate's arrays are views of one copy of the buffer, and the estimate is built
without its frozen ``__init__`` (:func:`~mirosot_sim.records.record_maker`). The process noise
terms are cached per dt
(the camera period, give or take the last bits of the clock). The covariance is recomputed every
frame: it does not settle bit for bit (at a constant dt it ends in a cycle of 2 to 4 frames, and
dt changes in its last bits in about 40 % of frames, dropouts disturb single objects). A *fast
path* takes the usual frame: every object tracked (the unseen ones coasting within the limit) and
no innovation near a manoeuvre, teleport or heading-reset threshold. Its screen is conservative
(a quarter of each squared threshold), so where it passes the general path would also make a
plain correction; both do the same operations on the same numbers and give bit-identical
estimates. Any other frame takes the general path.

Units: process noise spectral densities in m^2/s^3 (positions) and rad^2/s^3 (headings); priors in
m/s and rad/s; thresholds in m, rad, s.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import FloatArray
from mirosot_sim.teams import robot_ids as all_robot_ids
from mirosot_sim.vision.camera import Detections, frozen, wrap_angles
from mirosot_sim.vision.estimate import Estimate

if TYPE_CHECKING:
    from mirosot_sim.vision.batch import EstimatorBatch

MIN_POSITION_NOISE_M = 1.0e-4  # floor of the measurement std when the config says 0 (keeps S > 0)
MIN_HEADING_NOISE_RAD = 1.0e-4  # the same for headings

#: Channel strides: every object's x, every object's y, every robot's heading.
XS, YS, HEADINGS = slice(0, None, 3), slice(1, None, 3), slice(2, None, 3)


@dataclass(frozen=True, slots=True)
class EstimatorTuning:
    """Filter settings that are not a property of the camera (units in the names).

    The defaults were chosen on the default camera (1 mm, 1 degree, 60 Hz): a robot at constant
    velocity is estimated at its exposure time with about 0.8 of the raw position noise and a
    velocity error of about 3 cm/s RMS; a 2 m/s^2 acceleration costs about 2 mm of lag.
    """

    robot_accel_psd_m2_s3: float = 0.2  # white-noise acceleration spectral density, robot x, y
    ball_accel_psd_m2_s3: float = 0.5  # the same for the ball (rolling friction, soft bounces)
    heading_accel_psd_rad2_s3: float = 30.0  # the same for robot headings
    robot_speed_prior_mps: float = 2.0  # velocity std assumed at (re)initialisation
    ball_speed_prior_mps: float = 4.0
    spin_prior_rad_s: float = 10.0
    maneuver_gate_sigmas: float = 5.0  # innovation, in predicted stds, that reopens the rate
    robot_teleport_m: float = 0.05  # a jump beyond a frame's worth of any plausible motion
    ball_teleport_m: float = 0.15  # a 4 m/s ball bouncing head-on moves 13 cm against prediction
    heading_reset_rad: float = 1.0  # heading jump beyond any spin a frame can add
    max_coast_s: float = 0.5  # unseen longer than this: lost, held still, re-initialised when seen


class Estimator:
    """Filtered, latency-compensated poses and velocities of all robots and the ball.

    ``config``: the camera model (its noise is the filter's measurement noise); ``dt_s``: the
    camera period (s); ``robot_ids``: the row order of the detections (the snapshot's).

    One slot of a :class:`~mirosot_sim.vision.batch.EstimatorBatch`: built alone, a batch of
    one; ``EstimatorBatch.renew`` gives the estimator of a slot of a larger batch.
    """

    __slots__ = ("_batch", "_slot")

    def __init__(
        self,
        config: VisionConfig,
        dt_s: float,
        *,
        robot_ids: tuple[str, ...] = all_robot_ids(3),
        tuning: EstimatorTuning | None = None,
    ) -> None:
        from mirosot_sim.vision.batch import EstimatorBatch

        batch = EstimatorBatch(config, dt_s, robot_ids, 1, tuning=tuning)
        self._batch, self._slot = batch, 0

    @classmethod
    def of_slot(cls, batch: EstimatorBatch, slot: int) -> Estimator:
        """The estimator of ``batch``'s slot ``slot`` (what ``EstimatorBatch.renew`` returns)."""
        estimator = cls.__new__(cls)
        estimator._attach(batch, slot)
        return estimator

    def _attach(self, batch: EstimatorBatch, slot: int) -> None:
        self._batch, self._slot = batch, slot

    @property
    def robot_ids(self) -> tuple[str, ...]:
        return self._batch.robot_ids

    def reset(self, object_ids: Iterable[str] | None = None) -> None:
        """Forget the named objects (robot ids or ``"ball"``; all when None): the next detection of
        each re-initialises its filter. The match loop calls this after the referee places objects,
        so that a small placement is not mistaken for motion."""
        self._batch.reset(self._slot, object_ids)

    def update(self, detections: Detections) -> Estimate:
        """Fold in a delivered frame and return the estimate at ``detections.t_s`` (this slot
        alone when the batch has others)."""
        batch = self._batch
        if batch.size == 1:
            estimate = batch.update((detections,))[0]
        else:
            frames: list[Detections | None] = [None] * batch.size
            frames[self._slot] = detections
            estimate = batch.update(frames)[self._slot]
        assert estimate is not None
        return estimate


def truth_estimate(det: Detections) -> Estimate:
    """The perfect detections of a disabled vision, as an estimate (headings wrapped if needed)."""
    if det.robot_velocity is None or det.ball_velocity is None:
        raise ValueError(
            "vision is disabled but the detections carry no velocities: "
            "use a Camera built from the same VisionConfig"
        )
    pose: FloatArray = det.robot_pose
    theta = pose[:, 2]
    outside = (theta < -math.pi) | (theta >= math.pi)
    if outside.any():
        pose = pose.copy()
        pose[outside, 2] = wrap_angles(theta[outside])
        frozen(pose)
    n = len(det.robot_ids)
    return Estimate(
        t_s=det.t_s,
        robot_ids=det.robot_ids,
        robot_pose=pose,
        robot_velocity=det.robot_velocity,
        ball_position=det.ball_position,
        ball_velocity=det.ball_velocity,
        robot_tracked=frozen(np.ones(n, dtype=bool)),
        ball_tracked=True,
    )
