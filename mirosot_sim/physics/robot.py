"""Differential-drive robots with friction-limited wheels, driven by DC motors (SI units).

A robot is a cube (``robot.size_m``, ``robot.mass_kg``) with two driven wheels on the transverse
axis through its centre of mass, ``wheel_track_m`` apart; the passive caster carries no force.
Each wheel's ground force is solved by pymunk's constraint solver, as in pymunk's ``tank.py``:
a :class:`pymunk.PivotJoint` between the robot (at the wheel's contact point) and a *probe*
body, with ``max_bias = 0`` (velocities only, no position correction) and
``max_force = mu m g / 2`` (paper Eq. 17, ``N = m g / 2`` per wheel). The joint drives the
contact point's velocity toward the probe's anchor's, longitudinal and lateral together, and
caps the force's magnitude at ``mu N`` (a friction circle): a robot asked for more than ``mu g``
skids.

The probes are the wheels. Each is a dynamic body without shapes, very heavy in translation
(``PROBE_MASS_RATIO`` times the robot: its anchor does not move across the heading, so the
ground holds the wheel laterally) and with the wheel's inertia in rotation: its anchor sits
``PROBE_ARM_M`` from its centre across the heading (local (0, arm), the probe turned to the
robot's heading during the solve), so turning the probe at ``-w/arm`` moves the anchor at the
wheel's surface speed ``w`` along the heading, and its moment ``d arm^2`` makes the anchor a
mass ``d`` along the heading: the wheel's equivalent mass in the step, ``m_w + dt c`` (see
:class:`mirosot_sim.control.motor.WheelCoupling`). Every substep the speed loop gives the
command, and the probe is given the wheel's *free speed* (after the motor's drive and the
losses, before the ground); pymunk solves the wheels, the robots and all contacts together; the
wheel's new speed is the probe's anchor speed, ``-arm * omega``, and its load (the ground's
force along the heading and the losses' together) ``d (free - w') / dt``. Since the wheel is
inside the solve, the force opposes the contact point's slip relative to the wheel (Coulomb)
whatever else pushes the robot. The probe's push (its linear momentum, zero before the step) is
the whole ground force, lateral part included, read only for snapshots
(:meth:`RobotFleet.wheel_forces_xy`).

The losses (rolling resistance and drivetrain friction, :func:`wheel_loss_force`) are Coulomb
friction on each wheel's turn: a :class:`pymunk.SimpleMotor` at rate 0 between the probe and
the ground whose torque is capped at the losses' force times the arm. They are solved with the
rest, so they oppose the wheel's turn at the end of the step and hold a wheel at rest against
a smaller drive (static friction).

Every number here is per substep and vectorised over the wheels (left, right) of all robots of
all worlds of a batch (:class:`WheelBank`; a lone world is a batch of one): a substep is 6 to 8
numpy calls on small arrays, four of them matrix products with constant matrices, whatever the
number of worlds. :class:`RobotFleet` is one world's robots: its pymunk bodies and joints, and
views of its columns of the bank.

The state buffer this module reads and writes is the batch's body array (worlds, bodies, 6):
per world one row ``[angle, x, y, vx, vy, omega]`` (rad, m, m/s, rad/s) per body, the N robots
first, then the ball, then the 2N probes (robot i's left and right), then the static body.

:func:`reference_substep` is the same substep for one robot in plain Python, wheel by wheel, as
the physics reads (command, free speed, the solver's friction-limited force, wheel, body); the
tests hold the fast path to it at every substep of a match.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pymunk

from mirosot_sim.config.schema import Config
from mirosot_sim.control.motor import WheelCoupling, WheelMotor
from mirosot_sim.physics.bodyio import ANGLE, OMEGA, STATE_COLUMNS, VX, VY, X, Y
from mirosot_sim.physics.snapshot import robot_frame

FloatArray = npt.NDArray[np.float64]

#: Probe mass / robot mass: heavy enough that a probe's anchor moves by 1e-5 of the ground
#: force's impulse across the heading (the wheel's lateral grip) and along it.
PROBE_MASS_RATIO = 1.0e5
#: Distance (m) of a probe's anchor from the probe's centre, across the heading.
PROBE_ARM_M = 1.0

# Rows of the work array Z (features x robots, so that every feature is a contiguous row): the
# speed loops' offsets (u_ff/w + K) w_set, the wheels' free speeds (of the last substep until
# this one's are computed: with the wheels' speeds they give the loads the wheels felt, the
# ground's longitudinal force and the losses' together, d (free - w) / dt), the wheels' surface
# speeds, the motor commands, the heading during the solve. No matrix product's output overlaps
# its input rows.
_OFFSET = slice(0, 2)
_FREE = slice(2, 4)
_W = slice(4, 6)
_U = slice(6, 8)
_THETA = 8
_Z_ROWS = 9


def _clip_min_max(x: FloatArray, low: FloatArray, high: FloatArray, out: FloatArray) -> FloatArray:
    """``out = max(min(x, high), low)`` elementwise, in two numpy calls."""
    np.minimum(x, high, out=out)
    return np.maximum(out, low, out=out)


def clip_function() -> Callable[..., FloatArray]:
    """numpy's clip ufunc, or :func:`_clip_min_max` where it is missing or behaves differently.

    ``np.clip`` ends in a ufunc that clips in one call, but reaches it through Python wrappers
    that cost more than ``np.minimum`` and ``np.maximum`` together. The ufunc is private
    (``numpy._core.umath.clip``, ``numpy.core.umath.clip`` before numpy 2), so it is checked
    here against the two public calls, signed zeros, infinities and NaN included.
    """
    clip: object = None
    for module in ("numpy._core.umath", "numpy.core.umath"):
        try:
            clip = getattr(importlib.import_module(module), "clip", None)
        except ImportError:
            continue
        if clip is not None:
            break
    if not isinstance(clip, np.ufunc):
        return _clip_min_max
    x = np.array([-np.inf, -2.0, -1.0, -0.5, -0.0, 0.0, 0.5, 1.0, 2.0, np.inf, np.nan])
    low, high = np.full(x.shape, -1.0), np.ones(x.shape)
    want = _clip_min_max(x, low, high, out=np.empty(x.shape))
    got = clip(x, low, high, out=np.empty(x.shape))
    if want.tobytes() != got.tobytes():  # pragma: no cover - numpy changed underneath
        return _clip_min_max
    return clip


def dot_function() -> Callable[..., FloatArray]:
    """``np.dot`` without its ``__array_function__`` dispatch, or ``np.dot`` itself.

    ``np.dot`` first calls a Python dispatcher (for other array libraries' overrides) before
    its C implementation: about 0.2 microseconds a call, a third of a small product's cost, and
    a substep makes four. numpy keeps the C function as ``np.dot._implementation`` (NEP 18);
    it is checked here to give exactly what ``np.dot`` gives, ``out=`` included.
    """
    dot = getattr(np.dot, "_implementation", None)
    if not callable(dot):  # pragma: no cover - another numpy
        return np.dot
    a = np.arange(12.0).reshape(3, 4) / 7.0
    b = np.arange(8.0).reshape(4, 2) / 3.0
    want = np.dot(a, b)
    try:
        got = np.empty((3, 2))
        dot(a, b, out=got)
    except TypeError:  # pragma: no cover - another signature
        return np.dot
    if want.tobytes() != got.tobytes():  # pragma: no cover - numpy changed underneath
        return np.dot
    return dot  # type: ignore[no-any-return]


def robot_moment(mass_kg: float, size_m: float) -> float:
    """Moment of inertia (kg m^2) of a uniform cube about its vertical axis: m s^2 / 6."""
    return mass_kg * size_m * size_m / 6.0


def wheel_loss_force(config: Config) -> float:
    """The losses' force (N) at one wheel's surface: rolling resistance ``c_rr m g / 2`` and the
    drivetrain's friction torque over the wheel radius."""
    rc = config.robot
    rolling = rc.rolling_resistance * rc.mass_kg * config.physics.gravity_mps2 / 2.0
    return rolling + config.motor.drivetrain_friction_nm / rc.wheel_radius_m


def _view(a: FloatArray, shape: tuple[int, ...]) -> FloatArray:
    """``a`` reshaped without a copy (numpy raises if it would need one)."""
    return np.reshape(a, shape, copy=False)


class WheelBank:
    """The wheel model of ``size`` worlds of ``count`` robots each, one set of numpy calls a
    substep for all of them: the speed loops, the free speeds, the probes' rows and the wheels'
    speeds (see the module's docstring), and the rows a snapshot shows.

    The work array Z has a column per robot, world after world (world ``b``'s robots are columns
    ``b * count`` to ``(b + 1) * count``), and one spare column when there is a single robot in
    all: the speed loop's and the free speed's products then always have two columns or more,
    and numpy takes the same path for them (BLAS's product, fused multiply-adds) whatever the
    number of worlds. Every other product is taken world by world by numpy (``matmul`` over
    the leading axis, or ``dot`` over one axis), and everything else is elementwise: a world's
    bits do not depend on how many share the bank (``tests/physics/test_batch.py``).

    ``state`` is the batch's state buffer (size, bodies, 6), world ``b``'s rows ``state[b]``:
    the robots, the ball, the 2N probes (robot i's left and right), the static body.
    """

    def __init__(
        self, config: Config, count: int, size: int, state: FloatArray | None = None
    ) -> None:
        rc, mc = config.robot, config.motor
        self.count, self.size = count, size
        self.bodies = 3 * count + 2
        self.dt = config.physics.physics_dt_s
        self.mass = rc.mass_kg
        self.moment = robot_moment(rc.mass_kg, rc.size_m)
        self.half_track = rc.wheel_track_m / 2.0
        self.motor = WheelMotor.from_config(mc, rc)
        self.coupling = WheelCoupling.build(self.motor, self.dt, wheel_loss_force(config))
        #: Friction limit of one wheel (N): mu * m g / 2 (paper Eq. 17).
        self.wheel_force_limit_n = rc.ground_friction * rc.mass_kg * config.physics.gravity_mps2 / 2
        self.probe_mass = PROBE_MASS_RATIO * self.mass
        c = self.coupling
        if state is None:
            state = np.zeros((size, self.bodies, STATE_COLUMNS))
        if state.shape != (size, self.bodies, STATE_COLUMNS):
            raise ValueError(f"state buffer must be {(size, self.bodies, STATE_COLUMNS)}")
        self.state = state

        columns = count * size
        self.columns = columns
        width = columns + (columns == 1)
        self.z = np.zeros((_Z_ROWS, width))
        z = self.z
        self._clip = clip_function()  # the motor commands' clip to [-1, 1], one call
        self._dot = dot_function()  # the substep's matrix products, without numpy's dispatch
        self._one = np.ones((2, width))
        self._minus_one = -self._one
        m = self.motor  # set-points are clipped to the maximum speed, times (u_ff/w + K)
        self.max_target = m.max_speed_mps
        self.offset_gain = m.feed_forward_per_mps + m.loop_gain_per_mps
        # set_all_wheel_target_rows's bounds and gains, (2, columns)
        self._max_targets = np.full((2, columns), self.max_target)
        self._min_targets = -self._max_targets
        self._offset_gains = np.full((2, columns), self.offset_gain)
        self._e_theta = np.zeros(STATE_COLUMNS)
        self._e_theta[ANGLE] = 1.0
        self._e_theta[OMEGA] = self.dt
        #: Worlds whose commands were set by set_motor_commands (no speed loop), their commands.
        self.direct = np.zeros(size, dtype=bool)
        self._any_direct = False
        self._direct_u = np.zeros((2, width))
        self._direct_columns = np.zeros((2, width), dtype=bool)
        # The speed loop's unclipped command from [off, free, w] (the load the wheel felt in the
        # last substep is (d / dt) (free - w)), and the free speed from [w, u] (rows out).
        a_w, a_off, a_f = c.loop_row
        self.mass_per_dt = c.solve_mass_kg / self.dt
        self._loop_matrix = np.zeros((2, _W.stop))
        self._free_matrix = np.zeros((2, _U.stop - _W.start))
        for wheel in range(2):
            self._loop_matrix[wheel, _OFFSET.start + wheel] = a_off
            self._loop_matrix[wheel, _FREE.start + wheel] = a_f * self.mass_per_dt
            self._loop_matrix[wheel, _W.start + wheel] = a_w - a_f * self.mass_per_dt
            self._free_matrix[wheel, wheel] = c.wheel_mass_kg / c.solve_mass_kg
            self._free_matrix[wheel, 2 + wheel] = c.drive_impulse_ns / c.solve_mass_kg
        # Probe rows from Z: angle theta' + free dt / arm (it turns back to the heading theta'
        # during the step, since pymunk moves bodies before it solves), omega = -free / arm.
        rows = np.zeros((_Z_ROWS, 2 * STATE_COLUMNS))
        for wheel in range(2):
            col = wheel * STATE_COLUMNS
            rows[_THETA, col + ANGLE] = 1.0
            rows[_FREE.start + wheel, col + ANGLE] = self.dt / PROBE_ARM_M
            rows[_FREE.start + wheel, col + OMEGA] = -1.0 / PROBE_ARM_M
        self._probe_matrix = rows
        push = np.zeros((2 * STATE_COLUMNS, 4))  # probe rows -> [fx_L, fy_L, fx_R, fy_R]
        for wheel in range(2):
            push[wheel * STATE_COLUMNS + VX, 2 * wheel] = -self.probe_mass / self.dt
            push[wheel * STATE_COLUMNS + VY, 2 * wheel + 1] = -self.probe_mass / self.dt
        self.push_matrix = push
        self._trig = np.ones((size, count, 7))  # [cos, cos, sin, sin, 1, 1, 1] for the slip
        self._slip_matrix = slip_matrix(self.half_track)

        n = count
        #: The robots' rows (size, N, 6) and the probes' (size, N, 12: left, right) of the state.
        self.robot_rows = state[:, 0:n]
        self.probe_rows = _view(state[:, n + 1 : 3 * n + 1], (size, n, 2 * STATE_COLUMNS))
        #: The wheels' surface speeds (2, size, N): left, right.
        self.wheel_speeds = _view(z[_W, :columns], (2, size, n))
        self._wheel_t = np.moveaxis(self.wheel_speeds, 0, -1)  # (size, N, 2)
        self._slot_rows = [state[b, 0 : n + 1] for b in range(size)]  # robots, ball
        self._slot_probes = list(self.probe_rows)
        self._trig_one = np.ones((n, 7))  # observe_one's [cos, cos, sin, sin, 1, 1, 1]
        self._trig_cos, self._trig_sin = self._trig_one[:, 0:2], self._trig_one[:, 2:4]
        self._slip_terms = np.zeros((n, 7))
        self.pre_step, self.post_step = self._substep_functions()

    # --- per substep ------------------------------------------------------------------------------
    def _substep_functions(self) -> tuple[Callable[[], None], Callable[[], None]]:
        """:attr:`pre_step` and :attr:`post_step` of every world at once, closures over the
        arrays they use (a substep calls them once each; local names cost less than this
        object's attributes). A batch of one takes the same products on 2-D views of the same
        arrays (the calls numpy makes for each world are the same)."""
        assert PROBE_ARM_M == 1.0, "post_step's -omega is the anchor speed of a 1 m arm only"
        z, n, size, columns = self.z, self.count, self.size, self.columns
        dot, negative, clip, copyto = self._dot, np.negative, self._clip, np.copyto
        matmul = np.matmul if size > 1 else dot
        robots = self.robot_rows if size > 1 else self.robot_rows[0]
        probe_rows = self.probe_rows if size > 1 else self.probe_rows[0]
        shape = (size, n) if size > 1 else (n,)
        ztheta = _view(z[_THETA, :columns], shape)
        zt = _view(z[:, :columns].T, (*shape, _Z_ROWS))
        zu, zfree, z_loop, z_free = z[_U], z[_FREE], z[0 : _W.stop], z[_W.start : _U.stop]
        zw = self.wheel_speeds if size > 1 else self.wheel_speeds[:, 0]
        probe_omega = np.moveaxis(probe_rows[..., OMEGA::STATE_COLUMNS], -1, 0)
        e_theta, low, high = self._e_theta, self._minus_one, self._one
        loop_matrix, free_matrix, probe_matrix = (
            self._loop_matrix,
            self._free_matrix,
            self._probe_matrix,
        )
        direct_u, direct_columns = self._direct_u, self._direct_columns
        multiply, add, dt = np.multiply, np.add, self.dt
        thetas, omegas = robots[..., ANGLE], robots[..., OMEGA]
        heading = np.zeros(shape) if size > 1 else None

        def pre_step() -> None:
            """The commands, the wheels' free speeds, and the probes' rows in the state buffer."""
            if heading is None:
                dot(robots, e_theta, out=ztheta)  # the heading during the solve
            else:  # the same sum elementwise: numpy's N-D dot makes a BLAS call per robot
                multiply(omegas, dt, out=heading)
                add(thetas, heading, out=ztheta)
                add(ztheta, 0.0, out=ztheta)  # a -0 sum is +0, as the product's
            dot(loop_matrix, z_loop, out=zu)
            clip(zu, low, high, out=zu)
            if self._any_direct:  # the worlds driven by direct commands keep theirs
                copyto(zu, direct_u, where=direct_columns)
            dot(free_matrix, z_free, out=zfree)
            matmul(zt, probe_matrix, out=probe_rows)

        def post_step() -> None:
            """The wheels' speeds after the step: their probes' anchor speeds ``-arm omega``,
            for the 1 m arm ``-omega`` (the product's bits, a cheaper numpy call on these strided
            rows)."""
            negative(probe_omega, out=zw)

        return pre_step, post_step

    # --- per world --------------------------------------------------------------------------------
    def set_all_wheel_target_rows(self, targets: FloatArray) -> None:
        """Every world's speed-loop set-points at once from a (2, size * count) array (the left
        set-points, then the right, world after world): what each world's
        ``RobotFleet.set_wheel_target_rows`` does to its columns, elementwise, in one call."""
        offset = self.z[_OFFSET, : self.columns]
        self._clip(targets, self._min_targets, self._max_targets, out=offset)
        np.multiply(offset, self._offset_gains, out=offset)
        if self._any_direct:
            for slot in np.flatnonzero(self.direct).tolist():
                self.set_direct(slot, None)

    def columns_of(self, slot: int) -> slice:
        """World ``slot``'s columns of the work array."""
        return slice(slot * self.count, (slot + 1) * self.count)

    def clear(self, slot: int) -> None:
        """World ``slot``'s wheels as a new world's: at rest, no command, the speed loops on."""
        cols = self.columns_of(slot)
        self.z[:, cols] = 0.0
        self.set_direct(slot, None)

    def set_direct(self, slot: int, commands: FloatArray | None) -> None:
        """World ``slot``'s motor commands (2, N), held until its next set-points (None)."""
        cols = self.columns_of(slot)
        self.direct[slot] = commands is not None
        self._direct_columns[:, cols] = commands is not None
        self._direct_u[:, cols] = 0.0 if commands is None else commands
        self._any_direct = bool(self.direct.any())

    def saved(self, slots: Sequence[int]) -> tuple[npt.NDArray[np.intp], FloatArray, FloatArray]:
        """The state and work-array columns of ``slots`` (for :meth:`restore`)."""
        index = np.asarray(slots, dtype=np.intp)
        cols = (index[:, None] * self.count + np.arange(self.count)).ravel()
        return index, self.state[index], self.z[:, cols]

    def restore(self, saved: tuple[npt.NDArray[np.intp], FloatArray, FloatArray]) -> None:
        """Put back what :meth:`saved` kept: those worlds' state and wheels, bit for bit."""
        index, state, z = saved
        cols = (index[:, None] * self.count + np.arange(self.count)).ravel()
        self.state[index] = state
        self.z[:, cols] = z

    def observe(self, slots: Sequence[int] | None) -> tuple[FloatArray, FloatArray, FloatArray]:
        """What the snapshots of worlds ``slots`` (None: all) show, as new arrays over them:
        observation rows (K, N + 1, 13) (:data:`OBSERVE`) of the robots and the ball (the
        robots' last columns hold the wheel speeds), the wheels' slip (K, N, 2, 2) and their
        ground forces (K, N, 2, 2) (:meth:`RobotFleet.wheel_forces_xy`).

        The slip is the velocity of each wheel's contact point relative to its surface
        velocity, in the robot's frame: ``[..., wheel, 0]`` longitudinal (the point's speed
        along the heading minus the wheel's surface speed), ``[..., wheel, 1]`` lateral (its
        speed across the heading, to the robot's left; both wheels share it, since yaw moves
        points on the wheel axis only along the heading). It is the ground under the wheel
        relative to the wheel, so Coulomb reads ``dot(wheel_force, wheel_slip) <= 0``.
        """
        n = self.count
        if slots is None:
            state, probes, wheels = self.state[:, 0 : n + 1], self.probe_rows, self._wheel_t
        else:
            index = np.asarray(slots, dtype=np.intp)
            state, probes = self.state[index, 0 : n + 1], self.probe_rows[index]
            wheels = self._wheel_t[index]
        k = len(state)
        rows: FloatArray = np.matmul(state, OBSERVE)  # [x, y, theta, vx, vy, omega, ...]
        robots = rows[:, 0:n]
        theta = robots[:, :, 2:3]
        trig = self._trig[0:k]
        np.cos(theta, out=trig[:, :, 0:2])
        np.sin(theta, out=trig[:, :, 2:4])
        robots[:, :, WHEEL_COLUMNS] = wheels
        terms = np.multiply(robots[:, :, _OBS_SLIP], trig)
        slip: FloatArray = np.matmul(terms, self._slip_matrix)
        forces: FloatArray = np.matmul(probes, self.push_matrix)
        return rows, slip.reshape(k, n, 2, 2), forces.reshape(k, n, 2, 2)

    def observe_one(self, slot: int) -> tuple[FloatArray, FloatArray, FloatArray]:
        """:meth:`observe` of world ``slot`` alone, without the leading axis: the same products
        on that world's 2-D rows (fewer numpy calls' worth of overhead; the same bits)."""
        n, dot = self.count, self._dot
        rows: FloatArray = dot(self._slot_rows[slot], OBSERVE)
        robots = rows[0:n]
        theta = robots[:, 2:3]
        np.cos(theta, out=self._trig_cos)
        np.sin(theta, out=self._trig_sin)
        robots[:, WHEEL_COLUMNS] = self._wheel_t[slot]
        terms = self._slip_terms
        np.multiply(robots[:, _OBS_SLIP], self._trig_one, out=terms)
        slip: FloatArray = dot(terms, self._slip_matrix)
        forces: FloatArray = dot(self._slot_probes[slot], self.push_matrix)
        return rows, slip.reshape(n, 2, 2), forces.reshape(n, 2, 2)


class RobotFleet:
    """The N robots of one world: pymunk bodies, wheel probes and joints, and its part of the
    wheel model (its columns of a :class:`WheelBank`, its rows of the state buffer)."""

    def __init__(
        self,
        config: Config,
        count: int,
        static_body: pymunk.Body | None = None,
        bank: WheelBank | None = None,
        slot: int = 0,
    ) -> None:
        """``static_body``: the ground the losses' friction holds the wheels to (the space's);
        ``bank``, ``slot``: the wheel model this world is slot ``slot`` of (a bank of one of
        its own when not given)."""
        rc = config.robot
        if static_body is None:
            static_body = pymunk.Body(body_type=pymunk.Body.STATIC)
        if bank is None:
            bank = WheelBank(config, count, 1)
        if bank.count != count:
            raise ValueError(f"a bank of {bank.count} robots a world, not {count}")
        self.bank, self.slot, self.count = bank, slot, count
        self.dt, self.mass, self.moment = bank.dt, bank.mass, bank.moment
        self.half_track, self.motor, self.coupling = bank.half_track, bank.motor, bank.coupling
        self.wheel_force_limit_n = bank.wheel_force_limit_n
        self.probe_mass = bank.probe_mass

        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Poly] = []
        for _ in range(count):
            body = pymunk.Body(self.mass, self.moment)
            self.bodies.append(body)
            self.shapes.append(pymunk.Poly.create_box(body, (rc.size_m, rc.size_m)))
        c = self.coupling
        self.probes: list[pymunk.Body] = []
        self.joints: list[pymunk.PivotJoint] = []
        #: The losses' friction on each wheel's turn, in the space before the joints: pymunk
        #: solves constraints in order, so the ground joints have the last word each iteration.
        self.frictions: list[pymunk.SimpleMotor] = []
        for body in self.bodies:
            for side in (1.0, -1.0):  # left wheel at +y in the robot's frame, then right
                probe = pymunk.Body(self.probe_mass, c.solve_mass_kg * PROBE_ARM_M**2)
                joint = pymunk.PivotJoint(
                    body, probe, (0.0, side * self.half_track), (0.0, PROBE_ARM_M)
                )
                joint.max_bias = 0.0
                joint.max_force = self.wheel_force_limit_n
                self.probes.append(probe)
                self.joints.append(joint)
                if c.loss_force_n > 0.0:  # the losses: Coulomb friction on the wheel's turn
                    friction = pymunk.SimpleMotor(probe, static_body, 0.0)
                    friction.max_force = c.loss_force_n * PROBE_ARM_M
                    self.frictions.append(friction)

        z, cols = bank.z, bank.columns_of(slot)
        self._zw, self._zoff, self._zu, self._zfree = (
            z[_W, cols],
            z[_OFFSET, cols],
            z[_U, cols],
            z[_FREE, cols],
        )
        self._robots: FloatArray = bank.robot_rows[slot]
        self._probe_rows: FloatArray = bank.probe_rows[slot]
        self._mass_per_dt = bank.mass_per_dt
        self._push_matrix = bank.push_matrix
        self._clip = bank._clip
        self._max_target = np.full((2, count), bank.max_target)
        self._min_target = -self._max_target
        self._offset_gain = np.full((2, count), bank.offset_gain)

    # --- commands and state -----------------------------------------------------------------------
    def set_wheel_targets(self, targets: npt.ArrayLike) -> None:
        """Speed-loop set-points (N, 2) [left, right] in m/s, clamped to the maximum wheel speed."""
        t = np.asarray(targets, dtype=np.float64)
        if t.shape != (self.count, 2):
            raise ValueError(f"wheel targets must be ({self.count}, 2), got {t.shape}")
        self.set_wheel_target_rows(t.T)

    def set_wheel_target_rows(self, targets: FloatArray) -> None:
        """:meth:`set_wheel_targets` from a (2, N) array: the left set-points, then the right."""
        if targets.shape != (2, self.count):
            raise ValueError(f"wheel target rows must be (2, {self.count}), got {targets.shape}")
        offset = self._zoff
        self._clip(targets, self._min_target, self._max_target, out=offset)
        np.multiply(offset, self._offset_gain, out=offset)
        if self.bank.direct[self.slot]:
            self.bank.set_direct(self.slot, None)

    def set_motor_commands(self, commands: npt.ArrayLike) -> None:
        """Motor commands (N, 2) in [-1, 1], bypassing the speed loops until the next targets."""
        u = np.asarray(commands, dtype=np.float64)
        if u.shape != (self.count, 2):
            raise ValueError(f"motor commands must be ({self.count}, 2), got {u.shape}")
        self._zu[:] = np.clip(u, -1.0, 1.0).T
        self.bank.set_direct(self.slot, self._zu)

    @property
    def wheel_speeds(self) -> FloatArray:
        """Surface speeds (N, 2) [left, right] of the wheels (m/s); a copy."""
        return self._zw.T.copy()

    @property
    def ground_forces(self) -> FloatArray:
        """Longitudinal ground force (N, 2) on each robot at each wheel in the last step (N)."""
        return robot_frame(self.wheel_forces_xy(), self._robots[:, ANGLE])[:, :, 0]

    @property
    def wheel_loads(self) -> FloatArray:
        """The load (N, 2) on each wheel in the last step: the ground's longitudinal force and the
        losses', as the wheel felt them (N), ``d (free - w') / dt``; a copy."""
        loads: FloatArray = (self._zfree.T - self._zw.T) * self._mass_per_dt
        return loads

    def wheel_forces_xy(self) -> FloatArray:
        """Ground force (N, 2, 2) on each robot at each wheel [left, right] in the last step, in
        the field frame [x, y] (N): the probe's push ``-m_p v_p / dt`` (its velocity was zero
        before the step); a new array."""
        forces: FloatArray = np.dot(self._probe_rows, self._push_matrix)
        return forces.reshape(self.count, 2, 2)

    @property
    def motor_commands(self) -> FloatArray:
        """Motor commands (N, 2) [left, right] in [-1, 1] during the last step; a copy."""
        return self._zu.T.copy()

    @property
    def robot_rows(self) -> FloatArray:
        """The robots' rows (N, 6) ``[angle, x, y, vx, vy, omega]`` of the state buffer; a copy."""
        return self._robots.copy()

    @property
    def probe_rows(self) -> FloatArray:
        """The wheel probes' rows (N, 2, 6) [left, right] of the state buffer; a copy."""
        return self._probe_rows.reshape(self.count, 2, STATE_COLUMNS).copy()

    def set_wheel_speeds(self, index: int, left: float, right: float) -> None:
        """Set one robot's wheel surface speeds (m/s), as when it is placed."""
        self._zw[:, index] = (left, right)
        self._zfree[:, index] = (left, right)  # no load

    def rolling_wheel_speeds(
        self, theta: float, vx: float, vy: float, omega: float
    ) -> tuple[float, float]:
        """Wheel surface speeds (left, right) that roll without slip for this planar motion."""
        v = vx * math.cos(theta) + vy * math.sin(theta)
        return v - omega * self.half_track, v + omega * self.half_track


#: An observation row: [x, y, theta, vx, vy, omega] then, for the slip, [vx, vy, vy, vx, omega]
#: and the two wheel speeds (filled by :meth:`WheelBank.observe`).
_OBS_COLUMNS = 13
_OBS_SLIP = slice(6, 13)
WHEEL_COLUMNS = slice(11, 13)
OBSERVE = np.zeros((STATE_COLUMNS, _OBS_COLUMNS))
for _col, _src in enumerate((X, Y, ANGLE, VX, VY, OMEGA, VX, VY, VY, VX, OMEGA)):
    OBSERVE[_src, _col] = 1.0


def slip_matrix(half_track: float) -> FloatArray:
    """[vx c, vy c, vy s, vx s, omega, w_L, w_R] -> [long_L, lat_L, long_R, lat_R] (7 x 4)."""
    m = np.zeros((7, 4))
    m[[0, 2], 0] = m[[0, 2], 2] = 1.0  # v_long = vx cos + vy sin
    m[1, 1] = m[1, 3] = 1.0  # v_lat = vy cos - vx sin
    m[3, 1] = m[3, 3] = -1.0
    m[4, 0], m[4, 2] = -half_track, half_track
    m[5, 0] = m[6, 2] = -1.0
    return m


# --- the reference substep ------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ReferenceSubstep:
    """One robot's substep as :func:`reference_substep` computes it; pairs are (left, right)."""

    heading_rad: float  # the heading during the solve, theta + omega dt
    command: tuple[float, float]  # u during the step, in [-1, 1]
    free_speed_mps: tuple[float, float]  # the wheel after drive and losses, before the ground
    probe_rows: tuple[tuple[float, ...], tuple[float, ...]]  # what the solver is given
    wheel_speed_mps: tuple[float, float]  # w' after the step
    wheel_load_n: tuple[float, float]  # what slowed the wheel: ground force and losses
    ground_force_n: tuple[float, float]  # longitudinal ground force on the robot at each wheel
    ground_force_xy_n: tuple[tuple[float, float], tuple[float, float]]  # the whole force (x, y)
    traction_used: tuple[float, float]  # |ground force| / (mu N): 1 when the wheel skids
    body_force_n: tuple[float, float]  # the wheels' ground forces on the robot, summed (x, y)
    body_torque_nm: float  # ... and their moment about its centre


def reference_substep(
    fleet: RobotFleet,
    robot: Sequence[float],
    wheel_speeds: Sequence[float],
    last_load: Sequence[float],
    solve: Callable[[tuple[tuple[float, ...], ...]], Sequence[Sequence[float]]],
    *,
    set_points: Sequence[float] | None = None,
    commands: Sequence[float] | None = None,
) -> ReferenceSubstep:
    """One substep of one robot in plain Python, read as the physics (the fast path's reference).

    ``robot`` is its state row ``[angle, x, y, vx, vy, omega]`` before the substep,
    ``wheel_speeds`` the wheels' surface speeds (m/s), ``last_load`` their loads in the substep
    before (N, :attr:`RobotFleet.wheel_loads`); either the speed loops' ``set_points`` (m/s) or
    direct motor ``commands``. ``solve`` stands for pymunk: given the two probes' rows it returns
    their rows after the step (the friction-limited joints act in between). Left is at +y in
    the robot's frame. The stages, per wheel:

    1. heading: pymunk moves the bodies before it solves, so the solve sees theta + omega dt;
    2. command: the speed loop, implicit at the speed the wheel reaches under last substep's
       load, clipped to [-1, 1] (``WheelCoupling.command``); or the direct command, clipped;
    3. free speed: the wheel's momentum and the drive's impulse, less the losses' impulse
       (never past zero), over the wheel's mass in the solve, ``m_w + dt c``;
    4. solve: the probe (that mass along the heading) turns at ``-free / arm``; the joint
       drives the contact point and the probe's anchor together, its force capped at mu N, and
       the losses' friction resists the probe's turn;
    5. wheel: the anchor's speed after the step, its load from the speed it lost; the ground
       force from the probe's push (its momentum: its velocity was zero);
    6. body: the ground forces' sum and moment on the robot.
    """
    if (set_points is None) == (commands is None):
        raise ValueError("give either set_points or commands")
    m, c, dt, half, arm = fleet.motor, fleet.coupling, fleet.dt, fleet.half_track, PROBE_ARM_M
    theta, _, _, _, _, omega = (float(q) for q in robot)
    w = [float(q) for q in wheel_speeds]
    heading = theta + omega * dt  # 1.

    command = [0.0, 0.0]  # 2.
    for i in range(2):
        if set_points is not None:
            s = min(max(float(set_points[i]), -m.max_speed_mps), m.max_speed_mps)
            off = (m.feed_forward_per_mps + m.loop_gain_per_mps) * s
            command[i] = c.command(w[i], off, float(last_load[i]))
        else:
            assert commands is not None
            command[i] = _clip_unit(float(commands[i]))

    free = [c.free_speed(w[i], command[i]) for i in range(2)]  # 3.
    probe_rows = tuple(  # 4.
        (heading + free[i] * dt / arm, 0.0, 0.0, 0.0, 0.0, -free[i] / arm) for i in range(2)
    )
    after = solve(probe_rows)

    speed, load, force, force_xy = [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [(0.0, 0.0)] * 2
    used = [0.0, 0.0]
    cos_h, sin_h = math.cos(heading), math.sin(heading)
    for i in range(2):  # 5.
        speed[i] = -arm * float(after[i][OMEGA])
        load[i] = c.solve_mass_kg * (free[i] - speed[i]) / dt
        fx = -fleet.probe_mass * float(after[i][VX]) / dt
        fy = -fleet.probe_mass * float(after[i][VY]) / dt
        force_xy[i] = (fx, fy)
        force[i] = fx * cos_h + fy * sin_h
        used[i] = math.hypot(fx, fy) / fleet.wheel_force_limit_n

    # 6. the body: the left contact point is at +t/2 across the heading, the right at -t/2
    body_x = force_xy[0][0] + force_xy[1][0]
    body_y = force_xy[0][1] + force_xy[1][1]
    torque = (force[1] - force[0]) * half  # lateral forces on the wheel axis have no moment
    return ReferenceSubstep(
        heading_rad=heading,
        command=(command[0], command[1]),
        free_speed_mps=(free[0], free[1]),
        probe_rows=(probe_rows[0], probe_rows[1]),
        wheel_speed_mps=(speed[0], speed[1]),
        wheel_load_n=(load[0], load[1]),
        ground_force_n=(force[0], force[1]),
        ground_force_xy_n=(force_xy[0], force_xy[1]),
        traction_used=(used[0], used[1]),
        body_force_n=(body_x, body_y),
        body_torque_nm=torque,
    )


def _clip_unit(u: float) -> float:
    """A motor command clipped to [-1, 1]."""
    return min(max(u, -1.0), 1.0)
