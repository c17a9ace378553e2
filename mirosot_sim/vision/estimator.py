"""State estimation from camera frames: a bank of constant-velocity Kalman filters (SI units).

Every robot's x, y and heading and the ball's x, y is one *channel*: a 1-D constant-velocity
Kalman filter with state (value, rate), a white-noise-acceleration process model and a measurement
of the value. The channels are independent (x and y noise are independent and isotropic), so the
whole bank of ``2 (N + 1) + N`` channels is filtered with element-wise numpy operations on flat
arrays, with no per-object Python loop. Channel layout: ``[x of robots, x of ball, y of robots,
y of ball, heading of robots]``.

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
calls, not the arithmetic (and a 2-D or broadcast ufunc costs more than two 1-D ones). So the
filter is one flat buffer of 1-D segments (value, p01, rate, p11, p00, lagged value) updated in
place, the process noise terms are cached per dt (the camera period, give or take the last bits
of the clock), and a *fast path* takes the usual frame: every object tracked (the unseen ones
coasting within the limit) and no innovation near a manoeuvre, teleport or heading-reset
threshold. Its screen is conservative (a quarter of each squared threshold), so where it passes
the general path would also make a plain correction; both do the same operations on the same
numbers and give bit-identical estimates. Any other frame takes the general path.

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
from mirosot_sim.teams import BALL_ID, ROBOT_IDS
from mirosot_sim.vision.camera import BoolArray, Detections, frozen, wrap_angles
from mirosot_sim.vision.estimate import Estimate

MIN_POSITION_NOISE_M = 1.0e-4  # floor of the measurement std when the config says 0 (keeps S > 0)
MIN_HEADING_NOISE_RAD = 1.0e-4  # the same for headings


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
        robot_ids: tuple[str, ...] = ROBOT_IDS,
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
        self._channels = c = 2 * m + n
        rows = np.arange(n)
        self._pose_index = np.stack([rows, m + rows, 2 * m + rows], axis=1)  # (N, 3) channels
        self._ball_index = np.array([n, m + n])
        self._object_of_channel = np.concatenate([np.arange(m), np.arange(m), rows])

        pos_var = max(config.position_noise_m, MIN_POSITION_NOISE_M) ** 2
        head_var = max(config.heading_noise_rad, MIN_HEADING_NOISE_RAD) ** 2
        self._r = np.concatenate([np.full(2 * m, pos_var), np.full(n, head_var)])
        q_xy = np.append(np.full(n, tuning.robot_accel_psd_m2_s3), tuning.ball_accel_psd_m2_s3)
        self._q = np.concatenate([q_xy, q_xy, np.full(n, tuning.heading_accel_psd_rad2_s3)])
        prior_xy = np.append(np.full(n, tuning.robot_speed_prior_mps), tuning.ball_speed_prior_mps)
        self._rate_prior_var = (
            np.concatenate([prior_xy, prior_xy, np.full(n, tuning.spin_prior_rad_s)]) ** 2
        )
        teleport = np.append(np.full(n, tuning.robot_teleport_m), tuning.ball_teleport_m)
        self._teleport_sq = teleport**2
        self._gate_sq = tuning.maneuver_gate_sigmas**2
        self._max_coast_frames = round(tuning.max_coast_s / dt_s)
        # Per dt: dt as a 0-d array (a faster ufunc operand than a float), q dt^3/3, q dt^2/2, q dt.
        self._process_noise: dict[float, tuple[FloatArray, ...]] = {}

        # Fast-path screen: squared innovations at most gate^2 (p00 + r) and a quarter of the
        # squared teleport (x and y each within half of it) or heading-reset threshold.
        self._gate_sq_per_channel = np.full(c, self._gate_sq)
        self._screen_sq = 0.25 * np.concatenate(
            [self._teleport_sq, self._teleport_sq, np.full(n, tuning.heading_reset_rad**2)]
        )

        # Filter state at the exposure time self._t_s (None before the first frame), in one flat
        # buffer of segments of c channels: value, p01, rate, p11, p00 (the covariance [[p00, p01],
        # [p01, p11]]), and the value predicted to the delivery time. Value and p01, rate and p11
        # are neighbours so that the prediction moves both pairs in one operation.
        self._t_s: float | None = None
        self._filter = np.zeros(6 * c)
        segments = [self._filter[k * c : (k + 1) * c] for k in range(6)]
        self._value, self._p01, self._rate, self._p11, self._p00, self._lagged = segments
        self._value_p01 = self._filter[: 2 * c]
        self._rate_p11 = self._filter[2 * c : 4 * c]
        self._p00[:] = self._r
        self._p11[:] = self._rate_prior_var
        self._value_heading = self._value[2 * m :]
        self._lagged_heading = self._lagged[2 * m :]
        self._tracked: BoolArray = np.zeros(m, dtype=bool)
        self._all_tracked = False
        self._robot_tracked = frozen(self._tracked[:n].copy())  # the estimate's, shared
        self._ball_tracked = False
        self._unseen_frames = np.zeros(m, dtype=np.int64)
        self._coasting = False  # some of _unseen_frames may be non-zero
        # The estimate's arrays, gathered from the filter in one call: robot poses (lagged value),
        # robot velocities (rate), ball position (lagged value), ball velocity (rate).
        lagged, rate = 5 * c, 2 * c
        self._output_index = np.concatenate(
            [
                lagged + self._pose_index.ravel(),
                rate + self._pose_index.ravel(),
                lagged + self._ball_index,
                rate + self._ball_index,
            ]
        )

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
        z = np.empty(self._channels)
        z[self._pose_index] = det.robot_pose
        z[self._ball_index] = det.ball_position
        if not (self._all_tracked and self._correct_tracked(det, z)):
            self._correct_general(det, z, dt)

    def _predict(self, dt_s: float) -> None:
        """Step 1, in place: the state and covariance from the last exposure time to dt later."""
        terms = self._process_noise.get(dt_s)
        dt, q3, q2, q1 = terms if terms is not None else self._process_noise_terms(dt_s)
        step = self._rate_p11 * dt  # rate dt, p11 dt
        dt_p11 = step[self._channels :]
        p00_step = self._p01 + self._p01  # 2 p01, exactly
        p00_step += dt_p11
        p00_step *= dt
        p00_step += q3
        self._p00 += p00_step  # p00 += dt (2 p01 + dt p11) + q dt^3/3
        dt_p11 += q2
        self._value_p01 += step  # value += rate dt; p01 += dt p11 + q dt^2/2
        self._p11 += q1  # p11 += q dt

    def _process_noise_terms(self, dt: float) -> tuple[FloatArray, ...]:
        """dt (0-d), then q dt^3/3, q dt^2/2 and q dt per channel, into the cache by dt (the camera
        period give or take the last bits of the clock: a handful of values)."""
        if len(self._process_noise) >= 64:  # a jittery clock: do not grow without bound
            self._process_noise.clear()
        q = self._q
        terms = (np.array(dt), q * (dt**3 / 3.0), q * (dt**2 / 2.0), q * dt)
        self._process_noise[dt] = terms
        return terms

    def _correct_tracked(self, det: Detections, z: FloatArray) -> bool:
        """Step 2 when every object is tracked (the fast path): the plain Kalman correction of the
        seen objects and coasting of the others, if no innovation comes near a manoeuvre,
        teleport or heading-reset threshold and no unseen object reaches the coasting limit
        (True). Otherwise nothing is changed (False) and the general path takes the frame."""
        value, p00, p01 = self._value, self._p00, self._p01
        innovation = z - value
        seen: BoolArray | None = None  # per channel; None: all (the usual frame, no masking)
        if not (det.ball_seen and np.count_nonzero(det.robot_seen) == self._n):
            seen_object = self._seen_objects(det)
            unseen_frames = np.where(seen_object, 0, self._unseen_frames + 1)
            if np.count_nonzero(unseen_frames > self._max_coast_frames):
                return False  # lost: the general path lets go of it
            seen = seen_object[self._object_of_channel]
            innovation = np.where(seen, innovation, 0.0)
        heading = innovation[2 * self._m :]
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

    def _correct_general(self, det: Detections, z: FloatArray, dt: float) -> None:
        """Step 2 in every case: initialisation, manoeuvres, dropouts, coasting and loss."""
        n, m = self._n, self._m
        value, rate = self._value, self._rate
        p00, p01, p11, r = self._p00, self._p01, self._p11, self._r

        # Innovations of the seen channels (unseen: NaN measurement, zero innovation).
        seen_object = self._seen_objects(det)
        seen = seen_object[self._object_of_channel]
        innovation = np.where(seen, z - value, 0.0)
        innovation[2 * m :] = wrap_angles(innovation[2 * m :])
        sq = innovation * innovation
        beyond_gate = sq > self._gate_sq * (p00 + r)

        jump_sq = sq[:m] + sq[m : 2 * m]
        init_object = seen_object & (~self._tracked | (jump_sq > self._teleport_sq))
        init_heading = init_object[:n] | (
            seen_object[:n] & (np.abs(innovation[2 * m :]) > self._tuning.heading_reset_rad)
        )
        init = init_object[self._object_of_channel]
        init[2 * m :] = init_heading
        maneuver_object = beyond_gate[:m] | beyond_gate[m : 2 * m]
        gated = maneuver_object[self._object_of_channel]
        gated[2 * m :] = beyond_gate[2 * m :]
        maneuver = seen & ~init & gated

        # Manoeuvre: reopen the rate variance by the rate change that explains the innovation,
        # isotropic in x and y (added before the prediction, i.e. to P01 * dt, P00 * dt^2).
        if dt > 0.0 and maneuver.any():
            step_sq = np.concatenate([jump_sq, jump_sq, sq[2 * m :]])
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
        value[2 * m :] = wrap_angles(value[2 * m :])

        # Coasting and loss.
        self._unseen_frames = np.where(seen_object, 0, self._unseen_frames + 1)
        self._coasting = True
        self._tracked = (self._tracked | init_object) & (
            self._unseen_frames <= self._max_coast_frames
        )
        rate[~self._tracked[self._object_of_channel]] = 0.0  # lost: held where last estimated
        self._note_tracked()

    def _estimate_at(self, t_s: float) -> Estimate:
        """Step 3: the state predicted from the exposure time to ``t_s``, as an estimate."""
        assert self._t_s is not None
        lagged = self._lagged
        np.multiply(self._rate, t_s - self._t_s, out=lagged)
        lagged += self._value
        wrap_angles(self._lagged_heading, out=self._lagged_heading)
        out = frozen(self._filter.take(self._output_index))  # one fresh array; read-only views
        n = self._n
        robot_pose = out[: 3 * n].reshape(n, 3)
        robot_velocity = out[3 * n : 6 * n].reshape(n, 3)
        ball_position, ball_velocity = out[6 * n : 6 * n + 2], out[6 * n + 2 :]
        return Estimate(  # positional, in field order: measurably cheaper than keywords
            t_s,
            self._robot_ids,
            robot_pose,
            robot_velocity,
            ball_position,
            ball_velocity,
            self._robot_tracked,
            self._ball_tracked,
        )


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
