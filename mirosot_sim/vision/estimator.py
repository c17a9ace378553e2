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
one flat buffer of 1-D segments (value, p01, p00, lagged value, rate, p11, scratch) updated in
place, neighbours in one operation where they can be; the innovations are computed straight from
the frame's arrays (its layout is the filter's), the estimate's arrays are views of one copy of
the buffer, and the estimate is built without its frozen ``__init__``
(:func:`~mirosot_sim.records.record_maker`). The process noise terms are cached per dt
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

import numpy as np

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import FloatArray
from mirosot_sim.records import record_maker
from mirosot_sim.teams import BALL_ID, HOME
from mirosot_sim.teams import robot_ids as all_robot_ids
from mirosot_sim.vision.camera import (
    BoolArray,
    Detections,
    frozen,
    wrap_angles,
)
from mirosot_sim.vision.estimate import Estimate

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
    """

    def __init__(
        self,
        config: VisionConfig,
        dt_s: float,
        *,
        robot_ids: tuple[str, ...] = all_robot_ids(3),
        tuning: EstimatorTuning | None = None,
    ) -> None:
        if dt_s <= 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s}")
        self._config = config
        self._dt_s = dt_s
        self._tuning = tuning = tuning if tuning is not None else EstimatorTuning()
        self._robot_ids = robot_ids
        n = len(robot_ids)
        m = n + 1  # objects: robots then the ball
        self._n, self._m = n, m
        self._channels = c = 3 * n + 2
        # Channels in the camera's order: x, y, heading of each robot, then the ball's x, y.
        # Every third channel from 0 is an object's x, from 1 its y, from 2 a robot's heading.
        self._object_of_channel = np.append(np.repeat(np.arange(n), 3), [n, n])
        heading = np.zeros(c, dtype=bool)
        heading[HEADINGS] = True
        ball = self._object_of_channel == n

        pos_var = max(config.position_noise_m, MIN_POSITION_NOISE_M) ** 2
        head_var = max(config.heading_noise_rad, MIN_HEADING_NOISE_RAD) ** 2
        self._r = np.where(heading, head_var, pos_var)

        def per_channel(robot: float, ball_value: float, robot_heading: float) -> FloatArray:
            values = np.where(ball, ball_value, robot)
            values[heading] = robot_heading
            return values

        self._q = per_channel(
            tuning.robot_accel_psd_m2_s3,
            tuning.ball_accel_psd_m2_s3,
            tuning.heading_accel_psd_rad2_s3,
        )
        self._rate_prior_var = (
            per_channel(
                tuning.robot_speed_prior_mps, tuning.ball_speed_prior_mps, tuning.spin_prior_rad_s
            )
            ** 2
        )
        teleport = np.append(np.full(n, tuning.robot_teleport_m), tuning.ball_teleport_m)
        self._teleport_sq = teleport**2
        self._gate_sq = tuning.maneuver_gate_sigmas**2
        self._max_coast_frames = round(tuning.max_coast_s / dt_s)
        # Per dt: dt as a 0-d array (a faster ufunc operand than a float), q dt, and
        # [q dt^2/2, q dt^3/3] in one array.
        self._process_noise: dict[float, tuple[FloatArray, FloatArray, FloatArray]] = {}
        self._latency: dict[float, FloatArray] = {}  # delivery minus exposure time, as 0-d

        # Fast-path screen: squared innovations at most gate^2 (p00 + r) and a quarter of the
        # squared teleport (x and y each within half of it) or heading-reset threshold.
        self._gate_sq_per_channel = np.full(c, self._gate_sq)
        screen = self._teleport_sq[self._object_of_channel]
        screen[heading] = tuning.heading_reset_rad**2
        self._screen_sq = 0.25 * screen

        # Filter state at the exposure time self._t_s (None before the first frame), in one flat
        # buffer of segments of c channels: value, p01, p00 (the covariance [[p00, p01],
        # [p01, p11]]), the value predicted to the delivery time, rate, p11, and three segments
        # of scratch for the prediction. The order lets one operation cover neighbours: the
        # prediction's [rate, p11] dt and value, p01, p00 += its three increments, the
        # estimate's [lagged value, rate] copied out at once.
        self._t_s: float | None = None
        self._filter = np.zeros(9 * c)
        segments = [self._filter[k * c : (k + 1) * c] for k in range(9)]
        self._value, self._p01, self._p00, self._lagged, self._rate, self._p11 = segments[:6]
        self._increments = self._filter[6 * c : 9 * c]  # rate dt, p11 dt + q dt^2/2, dp00
        self._p00_step = segments[8]
        self._dt_p11 = segments[7]
        self._rate_p11 = self._filter[4 * c : 6 * c]
        self._dt_terms = self._filter[6 * c : 8 * c]  # [rate, p11] dt
        self._q_terms = self._filter[7 * c : 9 * c]  # += [q dt^2/2, q dt^3/3]
        self._moments = self._filter[0 : 3 * c]  # value, p01, p00
        self._output = self._filter[3 * c : 5 * c]  # lagged value, rate
        self._p00[:] = self._r
        self._p11[:] = self._rate_prior_var
        self._value_pose = self._value[: 3 * n].reshape(n, 3)
        self._value_ball = self._value[3 * n :]
        self._value_heading = self._value[HEADINGS]
        self._lagged_heading = self._lagged[HEADINGS]
        self._innovation = np.zeros(c)  # z - value, in place (the fast path)
        self._innovation_pose = self._innovation[: 3 * n].reshape(n, 3)
        self._innovation_ball = self._innovation[3 * n :]
        self._innovation_heading = self._innovation[HEADINGS]
        self._tracked: BoolArray = np.zeros(m, dtype=bool)
        self._all_tracked = False
        self._robot_tracked = frozen(self._tracked[:n].copy())  # the estimate's, shared
        self._ball_tracked = False
        self._unseen_frames = np.zeros(m, dtype=np.int64)
        self._coasting = False  # some of _unseen_frames may be non-zero

    @property
    def robot_ids(self) -> tuple[str, ...]:
        return self._robot_ids

    def reset(self, object_ids: Iterable[str] | None = None) -> None:
        """Forget the named objects (robot ids or ``"ball"``; all when None): the next detection of
        each re-initialises its filter. The match loop calls this after the referee places objects,
        so that a small placement is not mistaken for motion."""
        if object_ids is None:
            self._tracked[:] = False
        else:
            for object_id in object_ids:
                index = self._n if object_id == BALL_ID else self._robot_ids.index(object_id)
                self._tracked[index] = False
        self._note_tracked()

    def _note_tracked(self) -> None:
        """After a change of ``_tracked``: the flags the fast path and the estimates read."""
        self._all_tracked = np.count_nonzero(self._tracked) == self._m
        self._robot_tracked = frozen(self._tracked[: self._n].copy())
        self._ball_tracked = bool(self._tracked[self._n])

    def update(self, detections: Detections) -> Estimate:
        """Fold in a delivered frame and return the estimate at ``detections.t_s``."""
        if detections.robot_ids != self._robot_ids:
            raise ValueError(
                f"detections are for robots {detections.robot_ids}, the estimator for "
                f"{self._robot_ids}"
            )
        if not self._config.enabled:
            return _truth(detections)
        if self._t_s is None or detections.exposure_t_s > self._t_s:
            self._correct(detections)
        return self._estimate_at(detections.t_s)

    def _correct(self, det: Detections) -> None:
        dt = 0.0 if self._t_s is None else det.exposure_t_s - self._t_s
        self._t_s = det.exposure_t_s
        if dt > 0.0:
            self._predict(dt)
        if not (self._all_tracked and self._correct_tracked(det)):
            self._correct_general(det, dt)

    def _predict(self, dt_s: float) -> None:
        """Step 1, in place: the state and covariance from the last exposure time to dt later."""
        terms = self._process_noise.get(dt_s)
        dt, q1, q23 = terms if terms is not None else self._process_noise_terms(dt_s)
        np.multiply(self._rate_p11, dt, out=self._dt_terms)  # rate dt, p11 dt
        p00_step = self._p00_step
        np.add(self._p01, self._p01, out=p00_step)  # 2 p01, exactly
        p00_step += self._dt_p11
        p00_step *= dt
        self._q_terms += q23  # p11 dt + q dt^2/2; dt (2 p01 + dt p11) + q dt^3/3
        self._moments += self._increments  # value += rate dt, p01 += ..., p00 += ...
        self._p11 += q1  # p11 += q dt

    def _process_noise_terms(self, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """dt (0-d), q dt and [q dt^2/2, q dt^3/3] per channel, into the cache by dt (the camera
        period give or take the last bits of the clock: a handful of values)."""
        if len(self._process_noise) >= 64:  # a jittery clock: do not grow without bound
            self._process_noise.clear()
        q = self._q
        terms = (np.array(dt), q * dt, np.concatenate([q * (dt**2 / 2.0), q * (dt**3 / 3.0)]))
        self._process_noise[dt] = terms
        return terms

    def _correct_tracked(self, det: Detections) -> bool:
        """Step 2 when every object is tracked (the fast path): the plain Kalman correction of the
        seen objects and coasting of the others, if no innovation comes near a manoeuvre,
        teleport or heading-reset threshold and no unseen object reaches the coasting limit
        (True). Otherwise nothing is changed (False) and the general path takes the frame."""
        innovation, p00, p01 = self._innovation, self._p00, self._p01
        np.subtract(det.robot_pose, self._value_pose, out=self._innovation_pose)
        np.subtract(det.ball_position, self._value_ball, out=self._innovation_ball)
        seen: BoolArray | None = None  # per channel; None: all (the usual frame, no masking)
        if not (det.ball_seen and np.count_nonzero(det.robot_seen) == self._n):
            seen_object = self._seen_objects(det)
            unseen_frames = np.where(seen_object, 0, self._unseen_frames + 1)
            if np.count_nonzero(unseen_frames > self._max_coast_frames):
                return False  # lost: the general path lets go of it
            seen = seen_object[self._object_of_channel]
            innovation[~seen] = 0.0
        heading = self._innovation_heading
        wrap_angles(heading, out=heading)
        sq = innovation * innovation
        s = p00 + self._r
        limit = np.minimum(s * self._gate_sq_per_channel, self._screen_sq)
        if np.count_nonzero(np.less_equal(sq, limit)) != self._channels:  # NaN fails too
            return False
        k0 = p00 / s
        k1 = p01 / s
        if seen is not None:
            k0 = np.where(seen, k0, 0.0)
            k1 = np.where(seen, k1, 0.0)
        self._apply_gains(k0, k1, innovation)
        wrap_angles(self._value_heading, out=self._value_heading)
        if seen is None:
            if self._coasting:
                self._unseen_frames.fill(0)
                self._coasting = False
        else:
            self._unseen_frames = unseen_frames
            self._coasting = True
        return True

    def _seen_objects(self, det: Detections) -> BoolArray:
        """Per object (robots, then the ball): whether this frame saw it."""
        seen_object = np.empty(self._m, dtype=bool)
        seen_object[: self._n] = det.robot_seen
        seen_object[self._n] = det.ball_seen
        return seen_object

    def _apply_gains(self, k0: FloatArray, k1: FloatArray, innovation: FloatArray) -> None:
        """The Kalman correction with gains (k0, k1) per channel, in place (both paths)."""
        p01 = self._p01
        self._value += k0 * innovation
        self._rate += k1 * innovation
        self._p11 -= k1 * p01
        p01 -= k0 * p01
        self._p00 -= k0 * self._p00

    def _correct_general(self, det: Detections, dt: float) -> None:
        """Step 2 in every case: initialisation, manoeuvres, dropouts, coasting and loss."""
        n = self._n
        value, rate = self._value, self._rate
        p00, p01, p11, r = self._p00, self._p01, self._p11, self._r
        z = np.empty(self._channels)
        z[: 3 * n].reshape(n, 3)[:] = det.robot_pose
        z[3 * n :] = det.ball_position

        # Innovations of the seen channels (unseen: NaN measurement, zero innovation).
        seen_object = self._seen_objects(det)
        of_object = self._object_of_channel
        seen = seen_object[of_object]
        innovation = np.where(seen, z - value, 0.0)
        innovation[HEADINGS] = wrap_angles(innovation[HEADINGS])
        sq = innovation * innovation
        beyond_gate = sq > self._gate_sq * (p00 + r)

        jump_sq = sq[XS] + sq[YS]  # per object
        init_object = seen_object & (~self._tracked | (jump_sq > self._teleport_sq))
        init_heading = init_object[:n] | (
            seen_object[:n] & (np.abs(innovation[HEADINGS]) > self._tuning.heading_reset_rad)
        )
        init = init_object[of_object]
        init[HEADINGS] = init_heading
        maneuver_object = beyond_gate[XS] | beyond_gate[YS]
        gated = maneuver_object[of_object]
        gated[HEADINGS] = beyond_gate[HEADINGS]
        maneuver = seen & ~init & gated

        # Manoeuvre: reopen the rate variance by the rate change that explains the innovation,
        # isotropic in x and y (added before the prediction, i.e. to P01 * dt, P00 * dt^2).
        if dt > 0.0 and maneuver.any():
            step_sq = jump_sq[of_object]
            step_sq[HEADINGS] = sq[HEADINGS]
            extra = np.where(maneuver, step_sq / (dt * dt), 0.0)
            p00 += extra * (dt * dt)
            p01 += extra * dt
            p11 += extra

        # Kalman correction of the seen, tracked channels (gain zero elsewhere).
        correct = seen & ~init
        s = p00 + r
        self._apply_gains(
            np.where(correct, p00 / s, 0.0), np.where(correct, p01 / s, 0.0), innovation
        )

        # (Re)initialisation at the measurement.
        if init.any():
            value[init] = z[init]
            rate[init] = 0.0
            p00[init] = r[init]
            p01[init] = 0.0
            p11[init] = self._rate_prior_var[init]
        value[HEADINGS] = wrap_angles(value[HEADINGS])

        # Coasting and loss.
        self._unseen_frames = np.where(seen_object, 0, self._unseen_frames + 1)
        self._coasting = True
        self._tracked = (self._tracked | init_object) & (
            self._unseen_frames <= self._max_coast_frames
        )
        rate[~self._tracked[of_object]] = 0.0  # lost: held where last estimated
        self._note_tracked()

    def _estimate_at(self, t_s: float) -> Estimate:
        """Step 3: the state predicted from the exposure time to ``t_s``, as an estimate."""
        assert self._t_s is not None
        latency_s = t_s - self._t_s
        latency = self._latency.get(latency_s)
        if latency is None:
            if len(self._latency) >= 64:
                self._latency.clear()
            latency = self._latency[latency_s] = np.array(latency_s)
        lagged = self._lagged
        np.multiply(self._rate, latency, out=lagged)
        lagged += self._value
        wrap_angles(self._lagged_heading, out=self._lagged_heading)
        out = frozen(self._output.copy())  # one fresh array; read-only views of it
        n, c = self._n, self._channels
        return _new_estimate(  # positional, in field order
            t_s,
            self._robot_ids,
            out[: 3 * n].reshape(n, 3),  # robot_pose
            out[c : c + 3 * n].reshape(n, 3),  # robot_velocity
            out[3 * n : c],  # ball_position
            out[c + 3 * n :],  # ball_velocity
            self._robot_tracked,
            self._ball_tracked,
            HOME,
        )


#: Estimate(...) without its frozen __init__ and __post_init__ (the estimator's values are valid).
_new_estimate = record_maker(Estimate)


def _truth(det: Detections) -> Estimate:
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
