"""The camera and the estimator of B matches at once: each stage's arithmetic in one set of numpy
calls over (B, ...) arrays (metres, radians, seconds).

A single :class:`~mirosot_sim.vision.camera.Camera` or
:class:`~mirosot_sim.vision.estimator.Estimator` is one slot of a batch (a batch of one when built
alone), so a match and a vector env's matches run this code. The models are those modules'
docstrings; this module is how they run over a batch.

Slots: ``renew(b, ...)`` gives slot ``b`` a fresh camera (its own random generator) or estimator,
equal bit for bit to a newly constructed single one, and returns it. A per-tick call takes one
value per slot and ``active`` (None: all); a slot is advanced when it is active and its value
(snapshot, detections) is given, otherwise it is untouched bit for bit and its result is None.

Bits: per slot the results are exactly those of the slot alone. Every operation on the batch is an
element-wise ufunc (the same float operation on each element whatever the array's shape) or an
exact copy; no matrix product or reduction of floats is used. Random draws stay per slot: each
slot's generator fills its own row, in the order a single camera draws.

:class:`CameraBatch`, per tick: each observed slot draws ``3 N + 2`` standard normals and ``N + 1``
uniforms into row ``i`` of two fresh (k, ...) arrays (k observed slots), then the scaling, the
truth, the heading wrap and the dropout masks run once over them. The arrays become the frames
(read-only; never written again, so a strategy may keep an old one). The latency buffer is per
slot a ring of its last ``latency_frames + 1`` frames, each a row of one of those batch arrays;
the delivered list also tells the estimator which row of which array each frame is, so that the
estimator reads the measurements of many slots as one array when they share one.

:class:`EstimatorBatch`: the bank of B x (3 N + 2) Kalman channels in one buffer of segments
(9, B, channels). Per tick, the slots whose frame is new (its exposure stamp later than the last)
are corrected: all slots in place, or a gathered subset written back afterwards. The prediction
takes each slot's own dt. The fast path runs over those slots at once when every one passes its
screen; otherwise the general path runs over all of them (it gives the same bits as the fast path
where the screen passes: see the estimator's docstring). Step 3 (the latency compensation) runs
over the whole bank.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Sequence

import numpy as np

from mirosot_sim.config.schema import VisionConfig
from mirosot_sim.physics.snapshot import FloatArray, Snapshot
from mirosot_sim.records import record_maker
from mirosot_sim.teams import BALL_ID, HOME
from mirosot_sim.vision.camera import (
    BoolArray,
    Camera,
    Detections,
    frozen,
    new_detections,
    perfect_detections,
    wrap_angles,
)
from mirosot_sim.vision.estimate import Estimate
from mirosot_sim.vision.estimator import (
    HEADINGS,
    MIN_HEADING_NOISE_RAD,
    MIN_POSITION_NOISE_M,
    XS,
    YS,
    Estimator,
    EstimatorTuning,
    truth_estimate,
)

#: Up to this many observed slots the camera adds each slot's truth to its row; above, it
#: stacks the truths and adds them in one call (the same additions either way).
_STACK_TRUTH_FROM = 4

#: Where a delivered frame lives: the batch array of the frame values (k, 3 N + 2), its seen
#: flags (k, N + 1) and the row.
_Source = tuple[FloatArray, BoolArray, int]
#: A frame in a slot's latency ring: exposure time, robot poses, robot seen flags, ball position,
#: ball seen (read-only views), then its source.
_Frame = tuple[float, FloatArray, BoolArray, FloatArray, bool, _Source]


def _observed(
    size: int, values: Sequence[object | None], active: Sequence[bool] | None
) -> list[int]:
    """The slots advanced this tick: active and with a value, ascending."""
    if len(values) != size:
        raise ValueError(f"expected {size} values, one per slot, got {len(values)}")
    if size == 1 and active is None:
        return [] if values[0] is None else [0]
    if active is None:
        return [b for b, value in enumerate(values) if value is not None]
    if len(active) != size:
        raise ValueError(f"expected {size} active flags, one per slot, got {len(active)}")
    return [b for b, value in enumerate(values) if value is not None and active[b]]


class DeliveredFrames(list[Detections | None]):
    """What :meth:`CameraBatch.observe` returns: one detections (or None) per slot, and where
    each frame's arrays live, which :meth:`EstimatorBatch.update` uses when given this list."""

    __slots__ = ("made", "sources")
    made: list[Detections | None]  # the records as delivered (the list itself may be changed)
    sources: list[_Source | None]


def _delivered(made: list[Detections | None], sources: list[_Source | None]) -> DeliveredFrames:
    frames = DeliveredFrames(made)
    frames.made, frames.sources = made, sources
    return frames


class CameraBatch:
    """Noise, dropouts and latency of ``size`` cameras (see the module and camera docstrings)."""

    def __init__(self, config: VisionConfig, size: int) -> None:
        if size < 1:
            raise ValueError(f"a batch has at least one slot, got {size}")
        self.size = size
        self._config = config
        self._enabled = config.enabled
        self._rngs: list[np.random.Generator | None] = [None] * size
        self._rings: list[deque[_Frame]] = [
            deque(maxlen=config.latency_frames + 1) for _ in range(size)
        ]
        self._n = -1  # robots per frame (the noise scale is built for it)
        self._noise_scale = np.empty(0)  # per draw: x, y, heading of each robot, then ball x, y
        self._dropout_probability = np.array(config.dropout_probability)  # 0-d: a faster ufunc

    @property
    def config(self) -> VisionConfig:
        return self._config

    def renew(self, b: int, rng: np.random.Generator) -> Camera:
        """A fresh camera in slot ``b`` drawing from ``rng`` (== ``Camera(config, rng)``)."""
        self._rngs[b] = rng
        self._rings[b].clear()
        return Camera.of_slot(self, b)

    def observe(
        self, snapshots: Sequence[Snapshot | None], active: Sequence[bool] | None = None
    ) -> list[Detections | None]:
        """Expose a frame of each observed slot's snapshot and deliver the one due now."""
        rows = _observed(self.size, snapshots, active)
        if not self._enabled:
            out: list[Detections | None] = [None] * self.size
            for b in rows:
                out[b] = perfect_detections(snapshots[b])  # type: ignore[arg-type]
            return out
        return self._observe(rows, snapshots)

    def _observe(self, rows: list[int], snapshots: Sequence[Snapshot | None]) -> DeliveredFrames:
        size, k = self.size, len(rows)
        made: list[Detections | None] = [None] * size
        sources: list[_Source | None] = [None] * size
        if k == 0:
            return _delivered(made, sources)
        snaps: list[Snapshot] = (
            [snapshots[rows[0]]] if k == 1 else [snapshots[b] for b in rows]  # type: ignore[list-item,misc]
        )
        robot_ids = snaps[0].robot_ids
        n = len(robot_ids)
        for snap in snaps:
            if len(snap.robot_ids) != n:
                raise ValueError(
                    f"every slot's snapshot must have the same robots: {robot_ids} and "
                    f"{snap.robot_ids}"
                )
        if n != self._n:
            self._noise_scale = self._noise_scale_for(n)
            self._n = n
        measured, uniform = self._draw(rows, n)
        measured *= self._noise_scale
        few = k < _STACK_TRUTH_FROM
        poses: list[FloatArray] = []
        balls: list[FloatArray] = []
        if few:  # each slot's views first, its truth added through them
            for i, snap in enumerate(snaps):
                row = measured[i, : 3 * n].reshape(n, 3)
                row += snap.robot_pose
                poses.append(row)
                row = measured[i, 3 * n :]
                row += snap.ball_position
                balls.append(row)
        else:
            pose = measured[:, : 3 * n].reshape(k, n, 3)
            ball = measured[:, 3 * n :]
            pose += np.array([snap.robot_pose for snap in snaps])
            ball += np.array([snap.ball_position for snap in snaps])
        heading = measured[0, 2 : 3 * n : 3] if k == 1 else measured[:, 2 : 3 * n : 3]
        wrap_angles(heading, out=heading)
        seen = uniform >= self._dropout_probability
        ball_seen = [True] * k
        if np.count_nonzero(seen) < k * (n + 1):  # something was dropped
            measured[:, : 3 * n].reshape(k, n, 3)[~seen[:, :n]] = np.nan
            ball_seen = seen[:, n].tolist()
            measured[:, 3 * n :][~seen[:, n]] = np.nan
        # the frames: read-only views of the two arrays (nothing else holds them)
        seen.setflags(write=False)
        if few:
            for row in poses:
                row.setflags(write=False)
            for row in balls:
                row.setflags(write=False)
        else:
            pose.setflags(write=False)
            ball.setflags(write=False)
            poses, balls = list(pose), list(ball)
        rings = self._rings
        for i, b in enumerate(rows):
            snap = snaps[i]
            ring = rings[b]
            ring.append(
                (snap.t_s, poses[i], seen[i, :n], balls[i], ball_seen[i], (measured, seen, i))
            )
            exposure_t_s, due_pose, due_seen, due_ball, due_ball_seen, source = ring[0]
            made[b] = (
                new_detections(  # latency_frames ticks old once the ring is full, else the first
                    snap.t_s,
                    exposure_t_s,
                    snap.robot_ids,
                    due_pose,
                    due_seen,
                    due_ball,
                    due_ball_seen,
                    None,
                    None,
                )
            )
            sources[b] = source
        return _delivered(made, sources)

    def _draw(self, rows: list[int], n: int) -> tuple[FloatArray, FloatArray]:
        """Each observed slot's draws in its own row: ``3 n + 2`` normals (they become the
        frame: poses row by row, ball) and ``n + 1`` uniforms (the dropouts)."""
        c, k = 3 * n + 2, len(rows)
        rngs = self._rngs
        if k == 1:
            rng = rngs[rows[0]]
            if rng is None:
                raise ValueError(f"camera slot {rows[0]} has no camera yet: renew it first")
            measured = rng.standard_normal((1, c))
            uniform = rng.random((1, n + 1))
        else:
            measured = np.empty((k, c))
            uniform = np.empty((k, n + 1))
            for i, b in enumerate(rows):
                rng = rngs[b]
                if rng is None:
                    raise ValueError(f"camera slot {b} has no camera yet: renew it first")
                rng.standard_normal(out=measured[i])
                rng.random(out=uniform[i])
        return measured, uniform

    def _noise_scale_for(self, n: int) -> FloatArray:
        """Standard deviations of the ``3 n + 2`` normal draws (m, m, rad per robot; m, m)."""
        position, heading = self._config.position_noise_m, self._config.heading_noise_rad
        scale = np.append(np.tile([position, position, heading], n), [position, position])
        return scale[None]  # (1, draws): a camera of one multiplies by one shape


#: Estimate(...) without its frozen __init__ and __post_init__ (the estimator's values are valid).
_new_estimate = record_maker(Estimate)


def _headings(channels: FloatArray) -> FloatArray:
    """The heading channels of a bank's segment (k, channels): (k, N), or (N,) for one row (a
    1-D view: a strided 2-D one costs a ufunc twice as much)."""
    if channels.shape[0] == 1:
        return channels[0, HEADINGS]
    return channels[:, HEADINGS]


class _Measured:
    """The frames of the slots a correction works on: ``values`` (k, channels) in the filter's
    channel order, or (one slot's detections) its robot poses (N, 3) and ball position (2,);
    ``seen`` per object (k, objects), None when every object was seen."""

    __slots__ = ("ball", "pose", "seen", "values")

    def __init__(
        self,
        values: FloatArray | None,
        pose: FloatArray | None,
        ball: FloatArray | None,
        seen: BoolArray | None,
    ) -> None:
        self.values, self.pose, self.ball, self.seen = values, pose, ball, seen


class _Bank:
    """Views of a filter buffer (9, k, channels) and its per-object flags (k, objects): the
    slots a correction works on (the whole batch in place, or a gathered subset)."""

    __slots__ = (
        "dt_p11",
        "dt_terms",
        "filter",
        "increments",
        "innovation",
        "innovation_ball",
        "innovation_heading",
        "innovation_pose",
        "moments",
        "p00",
        "p00_step",
        "p01",
        "p11",
        "q_terms",
        "rate",
        "rate_p11",
        "tracked",
        "unseen",
        "value",
        "value_ball",
        "value_heading",
        "value_pose",
    )

    def __init__(self, filter_: FloatArray, tracked: BoolArray, unseen: np.ndarray) -> None:
        # Segments: value, p01, p00 (the covariance [[p00, p01], [p01, p11]]), the value
        # predicted to the delivery time, rate, p11, and three of scratch for the prediction.
        # The order lets one operation cover neighbours: the prediction's [rate, p11] dt and
        # value, p01, p00 += its three increments, the estimate's [lagged value, rate] at once.
        self.filter = filter_
        self.tracked = tracked
        self.unseen = unseen
        self.value, self.p01, self.p00 = filter_[0], filter_[1], filter_[2]
        self.rate, self.p11 = filter_[4], filter_[5]
        self.increments = filter_[6:9]  # rate dt, p11 dt + q dt^2/2, dp00
        self.p00_step = filter_[8]
        self.dt_p11 = filter_[7]
        self.rate_p11 = filter_[4:6]
        self.dt_terms = filter_[6:8]  # [rate, p11] dt
        self.q_terms = filter_[7:9]  # += [q dt^2/2, q dt^3/3]
        self.moments = filter_[0:3]  # value, p01, p00
        self.innovation = np.empty(filter_.shape[1:])  # z - value, in place (the fast path)
        n = (self.value.shape[1] - 2) // 3
        self.innovation_heading = _headings(self.innovation)
        self.value_heading = _headings(self.value)
        # one slot's frame (N, 3), (2,) is read into the row itself (numpy's quicker loop)
        self.innovation_pose = self.innovation[0, : 3 * n].reshape(n, 3)
        self.innovation_ball = self.innovation[0, 3 * n :]
        self.value_pose = self.value[0, : 3 * n].reshape(n, 3)
        self.value_ball = self.value[0, 3 * n :]


class EstimatorBatch:
    """Filtered, latency-compensated poses and velocities of ``size`` matches' robots and ball.

    ``config``: the camera model (its noise is the filter's measurement noise); ``dt_s``: the
    camera period (s); ``robot_ids``: the row order of the detections (the snapshots').
    """

    def __init__(
        self,
        config: VisionConfig,
        dt_s: float,
        robot_ids: Sequence[str],
        size: int,
        *,
        tuning: EstimatorTuning | None = None,
    ) -> None:
        if dt_s <= 0.0:
            raise ValueError(f"dt_s must be positive, got {dt_s}")
        if size < 1:
            raise ValueError(f"a batch has at least one slot, got {size}")
        self.size = size
        self._config = config
        self._enabled = config.enabled
        self._dt_s = dt_s
        self._tuning = tuning = tuning if tuning is not None else EstimatorTuning()
        self._robot_ids = robot_ids = tuple(robot_ids)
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
        # [q dt^2/2, q dt^3/3] as (2, 1, channels).
        self._process_noise: dict[float, tuple[FloatArray, FloatArray, FloatArray]] = {}
        self._latency: dict[float, FloatArray] = {}  # delivery minus exposure time, as 0-d

        # Fast-path screen: squared innovations at most gate^2 (p00 + r) and a quarter of the
        # squared teleport (x and y each within half of it) or heading-reset threshold.
        self._gate_sq_per_channel = np.full(c, self._gate_sq)
        screen = self._teleport_sq[self._object_of_channel]
        screen[heading] = tuning.heading_reset_rad**2
        self._screen_sq = 0.25 * screen
        # As rows (1, channels): the shape of a bank of one, whose ufuncs then take numpy's
        # loop for operands of one shape (a broadcast costs about twice as much).
        for name in ("_r", "_q", "_rate_prior_var", "_gate_sq_per_channel", "_screen_sq"):
            setattr(self, name, getattr(self, name)[None])
        self._fast_path = True  # False: every frame takes the general path (a test's reference)

        # Filter state of every slot at its exposure time (None before its first frame).
        self._t_s: list[float | None] = [None] * size
        self._filter = np.zeros((9, size, c))
        self._filter[2] = self._r
        self._filter[5] = self._rate_prior_var
        self._fresh = self._filter[:, 0].copy()  # a slot's state before its first frame
        self._tracked: BoolArray = np.zeros((size, m), dtype=bool)
        self._unseen = np.zeros((size, m), dtype=np.int64)
        self._bank = _Bank(self._filter, self._tracked, self._unseen)
        self._output = self._filter[3:5]  # lagged value, rate
        self._value, self._lagged, self._rate = self._filter[0], self._filter[3], self._filter[4]
        self._lagged_heading = _headings(self._filter[3])
        # Per slot: every object tracked, unseen_frames maybe non-zero, the estimate's flags.
        self._all_tracked = [False] * size
        self._coasting = [False] * size
        self._tracked_rows: list[list[bool]] = [[False] * m for _ in range(size)]
        self._robot_tracked = [frozen(np.zeros(n, dtype=bool)) for _ in range(size)]
        self._ball_tracked = [False] * size

    @property
    def robot_ids(self) -> tuple[str, ...]:
        return self._robot_ids

    def renew(self, b: int) -> Estimator:
        """A fresh estimator in slot ``b`` (== ``Estimator(config, dt_s, robot_ids=...)``)."""
        self._t_s[b] = None
        self._filter[:, b] = self._fresh
        self._tracked[b] = False
        self._unseen[b] = 0
        self._coasting[b] = False
        self._note_tracked(b)
        return Estimator.of_slot(self, b)

    def reset(self, b: int, object_ids: Iterable[str] | None = None) -> None:
        """Slot ``b`` forgets the named objects (robot ids or ``"ball"``; all when None): the
        next detection of each re-initialises its filter (see :meth:`Estimator.reset`)."""
        if object_ids is None:
            self._tracked[b] = False
        else:
            row = self._tracked[b]
            for object_id in object_ids:
                index = self._n if object_id == BALL_ID else self._robot_ids.index(object_id)
                row[index] = False
        self._note_tracked(b)

    def _note_tracked(self, b: int) -> None:
        """After a change of slot ``b``'s tracked flags: those the fast path and estimates read."""
        flags = self._tracked[b].tolist()
        if flags != self._tracked_rows[b]:
            self._tracked_rows[b] = flags
            self._robot_tracked[b] = frozen(self._tracked[b, : self._n].copy())
            self._ball_tracked[b] = flags[self._n]
        self._all_tracked[b] = all(flags)

    def update(
        self, detections: Sequence[Detections | None], active: Sequence[bool] | None = None
    ) -> list[Estimate | None]:
        """Fold in each observed slot's delivered frame; its estimate at ``detections.t_s``."""
        rows = _observed(self.size, detections, active)
        dets: Sequence[Detections] = detections  # type: ignore[assignment]
        robot_ids = self._robot_ids
        for b in rows:
            ids = dets[b].robot_ids
            if ids is not robot_ids and ids != robot_ids:
                raise ValueError(
                    f"detections are for robots {ids}, the estimator for {robot_ids}"
                    + (f" (slot {b})" if self.size > 1 else "")
                )
        out: list[Estimate | None] = [None] * self.size
        if not self._enabled:
            for b in rows:
                out[b] = truth_estimate(dets[b])
            return out
        t_s = self._t_s
        correcting = []
        for b in rows:
            last = t_s[b]
            if last is None or dets[b].exposure_t_s > last:
                correcting.append(b)
        if correcting:
            self._correct(correcting, dets)
        return self._estimates(rows, dets, out)

    def _correct(self, rows: list[int], dets: Sequence[Detections]) -> None:
        """Steps 1 and 2 for the slots ``rows`` (ascending), each with a new frame."""
        t_s = self._t_s
        dts = []
        for b in rows:
            last, exposure = t_s[b], dets[b].exposure_t_s
            dts.append(0.0 if last is None else exposure - last)
            t_s[b] = exposure
        whole = len(rows) == self.size
        bank = (
            self._bank
            if whole
            else _Bank(self._filter[:, rows], self._tracked[rows], self._unseen[rows])
        )
        frames = self._measurements(rows, dets)
        if (dts[0] if len(dts) == 1 else max(dts)) > 0.0:
            # A slot at its first frame (dt 0) has its fresh state: predicting it by 0 adds
            # zeros to zeros and positive variances, which leaves every bit as it is.
            self._predict(bank, dts)
        all_tracked = self._all_tracked
        fast = self._fast_path and (
            all_tracked[rows[0]] if len(rows) == 1 else all(all_tracked[b] for b in rows)
        )
        general = not (fast and self._correct_tracked(bank, rows, frames))
        if general:
            self._correct_general(bank, rows, frames, dts)
        if not whole:
            self._filter[:, rows] = bank.filter
            self._tracked[rows] = bank.tracked
            self._unseen[rows] = bank.unseen
        if general:
            for b in rows:
                self._note_tracked(b)

    def _measurements(self, rows: list[int], dets: Sequence[Detections]) -> _Measured:
        """The frames of the slots ``rows``: the camera's batch arrays themselves when the frames
        are rows of one, one slot's own arrays, or else gathered."""
        k, n = len(rows), self._n
        if type(dets) is DeliveredFrames:
            source = dets.sources[rows[0]]
            if source is not None:
                values, seen = source[0], source[1]
                picked = []
                made, sources = dets.made, dets.sources
                for b in rows:
                    source = sources[b]
                    if source is None or source[0] is not values or dets[b] is not made[b]:
                        break
                    picked.append(source[2])
                else:
                    if len(picked) != values.shape[0]:  # not every row in order: a subset
                        values, seen = values[picked], seen[picked]
                    all_seen = np.count_nonzero(seen) == k * self._m
                    return _Measured(values, None, None, None if all_seen else seen)
        if k == 1:
            det = dets[rows[0]]
            seen_object = None
            if not (det.ball_seen and np.count_nonzero(det.robot_seen) == n):
                seen_object = np.empty((1, self._m), dtype=bool)
                seen_object[0, :n] = det.robot_seen
                seen_object[0, n] = det.ball_seen
            return _Measured(None, det.robot_pose, det.ball_position, seen_object)
        values = np.empty((k, self._channels))
        pose = values[:, : 3 * n].reshape(k, n, 3)
        ball = values[:, 3 * n :]
        seen = np.empty((k, self._m), dtype=bool)
        for i, b in enumerate(rows):
            det = dets[b]
            pose[i] = det.robot_pose
            ball[i] = det.ball_position
            seen[i, :n] = det.robot_seen
            seen[i, n] = det.ball_seen
        all_seen = np.count_nonzero(seen) == k * self._m
        return _Measured(values, None, None, None if all_seen else seen)

    def _predict(self, bank: _Bank, dts: list[float]) -> None:
        """Step 1, in place: each slot's state and covariance from its last exposure time to
        its dt later."""
        first = dts[0]
        if len(dts) == 1 or all(dt == first for dt in dts):
            terms = self._process_noise.get(first)
            dt, q1, q23 = terms if terms is not None else self._process_noise_terms(first)
        else:
            q = self._q
            dt = np.array(dts)[:, None]
            q1 = q * dt
            halves = [d**2 / 2.0 for d in dts]
            thirds = [d**3 / 3.0 for d in dts]
            q23 = q * np.array([halves, thirds])[:, :, None]
        np.multiply(bank.rate_p11, dt, out=bank.dt_terms)  # rate dt, p11 dt
        p00_step = bank.p00_step
        np.add(bank.p01, bank.p01, out=p00_step)  # 2 p01, exactly
        p00_step += bank.dt_p11
        p00_step *= dt
        bank.q_terms += q23  # p11 dt + q dt^2/2; dt (2 p01 + dt p11) + q dt^3/3
        bank.moments += bank.increments  # value += rate dt, p01 += ..., p00 += ...
        bank.p11 += q1  # p11 += q dt

    def _process_noise_terms(self, dt: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """dt (0-d), q dt and [q dt^2/2, q dt^3/3] per channel, into the cache by dt (the camera
        period give or take the last bits of the clock: a handful of values)."""
        if len(self._process_noise) >= 64:  # a jittery clock: do not grow without bound
            self._process_noise.clear()
        q = self._q
        terms = (np.array(dt), q * dt, np.stack([q * (dt**2 / 2.0), q * (dt**3 / 3.0)]))
        self._process_noise[dt] = terms
        return terms

    def _correct_tracked(self, bank: _Bank, rows: list[int], frames: _Measured) -> bool:
        """Step 2 when every object of every slot is tracked (the fast path): the plain Kalman
        correction of the seen objects and coasting of the others, if no innovation comes near
        a manoeuvre, teleport or heading-reset threshold and no unseen object reaches the
        coasting limit (True). Otherwise nothing is changed (False): the general path takes
        the frames."""
        innovation, p00, p01 = bank.innovation, bank.p00, bank.p01
        if frames.values is not None:
            np.subtract(frames.values, bank.value, out=innovation)
        else:  # one slot's detections (broadcast over the bank's one row)
            pose, ball = frames.pose, frames.ball
            assert pose is not None and ball is not None
            np.subtract(pose, bank.value_pose, out=bank.innovation_pose)
            np.subtract(ball, bank.value_ball, out=bank.innovation_ball)
        k = len(rows)
        seen: BoolArray | None = None  # per channel; None: all (the usual frame, no masking)
        seen_object = frames.seen
        if seen_object is not None:
            unseen_frames = np.where(seen_object, 0, bank.unseen + 1)
            if np.count_nonzero(unseen_frames > self._max_coast_frames):
                return False  # lost: the general path lets go of it
            seen = seen_object[:, self._object_of_channel]
            innovation[~seen] = 0.0
        heading = bank.innovation_heading
        wrap_angles(heading, out=heading)
        sq = innovation * innovation
        s = p00 + self._r
        limit = np.minimum(s * self._gate_sq_per_channel, self._screen_sq)
        if np.count_nonzero(np.less_equal(sq, limit)) != k * self._channels:  # NaN fails too
            return False
        k0 = p00 / s
        k1 = p01 / s
        if seen is not None:
            k0 = np.where(seen, k0, 0.0)
            k1 = np.where(seen, k1, 0.0)
        self._apply_gains(bank, k0, k1, innovation)
        wrap_angles(bank.value_heading, out=bank.value_heading)
        coasting = self._coasting
        if seen is None:
            if coasting[rows[0]] if len(rows) == 1 else any(coasting[b] for b in rows):
                bank.unseen.fill(0)
                for b in rows:
                    coasting[b] = False
        else:
            bank.unseen[:] = unseen_frames
            for b in rows:
                coasting[b] = True
        return True

    @staticmethod
    def _apply_gains(bank: _Bank, k0: FloatArray, k1: FloatArray, innovation: FloatArray) -> None:
        """The Kalman correction with gains (k0, k1) per channel, in place (both paths)."""
        p01 = bank.p01
        bank.value += k0 * innovation
        bank.rate += k1 * innovation
        bank.p11 -= k1 * p01
        p01 -= k0 * p01
        bank.p00 -= k0 * bank.p00

    def _correct_general(
        self,
        bank: _Bank,
        rows: list[int],
        frames: _Measured,
        dts: list[float],
    ) -> None:
        """Step 2 in every case: initialisation, manoeuvres, dropouts, coasting and loss."""
        n, k = self._n, len(rows)
        z = frames.values
        if z is None:
            z = np.empty((k, self._channels))
            z[:, : 3 * n].reshape(k, n, 3)[:] = frames.pose
            z[:, 3 * n :] = frames.ball
        seen_object = frames.seen
        if seen_object is None:
            seen_object = np.ones((k, self._m), dtype=bool)
        value, rate = bank.value, bank.rate
        p00, p01, p11, r = bank.p00, bank.p01, bank.p11, self._r

        # Innovations of the seen channels (unseen: NaN measurement, zero innovation).
        of_object = self._object_of_channel
        seen = seen_object[:, of_object]
        innovation = np.where(seen, z - value, 0.0)
        innovation[:, HEADINGS] = wrap_angles(innovation[:, HEADINGS])
        sq = innovation * innovation
        beyond_gate = sq > self._gate_sq * (p00 + r)

        jump_sq = sq[:, XS] + sq[:, YS]  # per object
        init_object = seen_object & (~bank.tracked | (jump_sq > self._teleport_sq))
        init_heading = init_object[:, :n] | (
            seen_object[:, :n] & (np.abs(innovation[:, HEADINGS]) > self._tuning.heading_reset_rad)
        )
        init = init_object[:, of_object]
        init[:, HEADINGS] = init_heading
        maneuver_object = beyond_gate[:, XS] | beyond_gate[:, YS]
        gated = maneuver_object[:, of_object]
        gated[:, HEADINGS] = beyond_gate[:, HEADINGS]
        maneuver = seen & ~init & gated

        # Manoeuvre: reopen the rate variance by the rate change that explains the innovation,
        # isotropic in x and y (added before the prediction, i.e. to P01 * dt, P00 * dt^2), in
        # the slots that have one (and a dt).
        reopen = maneuver.any(axis=1)
        reopen &= np.array(dts) > 0.0
        if reopen.any():
            dt = np.array(dts)[:, None]
            dt2 = dt * dt
            step_sq = jump_sq[:, of_object]
            step_sq[:, HEADINGS] = sq[:, HEADINGS]
            extra = np.zeros_like(step_sq)
            np.divide(step_sq, dt2, out=extra, where=maneuver & reopen[:, None])
            where = np.broadcast_to(reopen[:, None], extra.shape)
            np.add(p00, extra * dt2, out=p00, where=where)
            np.add(p01, extra * dt, out=p01, where=where)
            np.add(p11, extra, out=p11, where=where)

        # Kalman correction of the seen, tracked channels (gain zero elsewhere).
        correct = seen & ~init
        s = p00 + r
        self._apply_gains(
            bank, np.where(correct, p00 / s, 0.0), np.where(correct, p01 / s, 0.0), innovation
        )

        # (Re)initialisation at the measurement.
        if init.any():
            shape = value.shape
            value[init] = z[init]
            rate[init] = 0.0
            p00[init] = np.broadcast_to(r, shape)[init]
            p01[init] = 0.0
            p11[init] = np.broadcast_to(self._rate_prior_var, shape)[init]
        value[:, HEADINGS] = wrap_angles(value[:, HEADINGS])

        # Coasting and loss.
        unseen = bank.unseen
        unseen[:] = np.where(seen_object, 0, unseen + 1)
        for b in rows:
            self._coasting[b] = True
        tracked = bank.tracked
        tracked[:] = (tracked | init_object) & (unseen <= self._max_coast_frames)
        rate[~tracked[:, of_object]] = 0.0  # lost: held where last estimated

    def _estimates(
        self, rows: list[int], dets: Sequence[Detections], out: list[Estimate | None]
    ) -> list[Estimate | None]:
        """Step 3: each observed slot's state predicted from its exposure time to the frame's
        delivery time, as an estimate."""
        t_s, size = self._t_s, self.size
        if size == 1:
            latencies = [dets[0].t_s - t_s[0]] if rows else []  # type: ignore[operator]
        else:
            latencies = [dets[b].t_s - t_s[b] for b in rows]  # type: ignore[operator]
        first = latencies[0] if latencies else 0.0
        if len(rows) == size and (size == 1 or all(lat == first for lat in latencies)):
            latency = self._latency.get(first)
            if latency is None:
                if len(self._latency) >= 64:
                    self._latency.clear()
                latency = self._latency[first] = np.array(first)
        else:  # per slot (0 where not observed: its lagged value is not read)
            latency = np.zeros((size, 1))
            latency[rows, 0] = latencies
        lagged = self._lagged
        np.multiply(self._rate, latency, out=lagged)
        lagged += self._value
        wrap_angles(self._lagged_heading, out=self._lagged_heading)
        # one fresh array, flat: per slot b, segment 0 (lagged value) at b c, 1 (rate) at (B + b) c
        estimate = frozen(self._output.copy()).reshape(-1)
        n, c = self._n, self._channels
        robot_ids, robot_tracked, ball_tracked = (
            self._robot_ids,
            self._robot_tracked,
            self._ball_tracked,
        )
        for b in rows:
            at, rate_at = b * c, (size + b) * c
            out[b] = _new_estimate(  # positional, in field order
                dets[b].t_s,
                robot_ids,
                estimate[at : at + 3 * n].reshape(n, 3),  # robot_pose
                estimate[rate_at : rate_at + 3 * n].reshape(n, 3),  # robot_velocity
                estimate[at + 3 * n : at + c],  # ball_position
                estimate[rate_at + 3 * n : rate_at + c],  # ball_velocity
                robot_tracked[b],
                ball_tracked[b],
                HOME,
            )
        return out
