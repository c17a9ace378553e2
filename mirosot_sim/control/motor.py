"""DC motor and wheel speed loop of one driven wheel, seen at the wheel's surface (numpy only).

Units: forces in N, speeds in m/s of the wheel's surface (``r * omega_wheel``), masses in kg,
time in s, commands ``u`` in [-1, 1] (the fraction of the supply voltage).

Everything is expressed at the wheel's contact patch so that the wheel and the robot speak the
same language:

- the motor's torque ``tau = stall * (u - omega_w / omega_nl)`` becomes a drive force
  ``f = F_stall * u - c * w`` with ``F_stall = stall / r`` and back-EMF damping
  ``c = stall / (r^2 omega_nl)`` (N per m/s), ``w = r * omega_w``;
- the wheel and gearbox inertia ``J`` becomes an equivalent mass ``m_w = J / r^2``;
- the wheel obeys ``m_w dw/dt = f - F_ground`` where ``F_ground`` is the longitudinal ground
  force on the robot at that wheel (the ground pushes the wheel back by as much).

The speed loop (one per wheel, run every physics substep) is proportional with feed-forward of
the steady-state (no-load) command ``u_ff = w_set / (r omega_nl)``:
``u = clip(u_ff + K (w_set - w), -1, 1)``, with ``w_set`` clamped to the robot's maximum wheel
speed. All functions are vectorised: they take arrays of any shape (the physics passes (N, 2)).

How the wheel, its speed loop and its losses enter the ground solver is in
:class:`WheelCoupling`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import MotorConfig, RobotConfig

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class WheelMotor:
    """One wheel's DC motor and speed loop at the wheel surface (N, N/(m/s), kg, m/s)."""

    stall_force_n: float  # stall torque / wheel radius
    damping_n_per_mps: float  # back-EMF: stall torque / (r^2 * no-load speed)
    equivalent_mass_kg: float  # wheel and gearbox inertia / r^2
    loop_gain_per_mps: float  # speed loop: command per (m/s) of speed error
    feed_forward_per_mps: float  # steady-state command per (m/s) of set-point: 1 / (r omega_nl)
    max_speed_mps: float  # set-points are clamped to +-this

    @classmethod
    def from_config(cls, motor: MotorConfig, robot: RobotConfig) -> WheelMotor:
        r = robot.wheel_radius_m
        return cls(
            stall_force_n=motor.stall_torque_nm / r,
            damping_n_per_mps=motor.stall_torque_nm / (r * r * motor.no_load_speed_rad_s),
            equivalent_mass_kg=motor.wheel_inertia_kgm2 / (r * r),
            loop_gain_per_mps=motor.speed_loop_gain,
            feed_forward_per_mps=1.0 / (r * motor.no_load_speed_rad_s),
            max_speed_mps=robot.max_wheel_speed_mps,
        )

    @property
    def no_load_speed_mps(self) -> float:
        """Surface speed at full command and no load."""
        return self.stall_force_n / self.damping_n_per_mps

    def clamp_targets(self, w_set: npt.ArrayLike) -> FloatArray:
        """Set-points clamped to the maximum wheel speed."""
        w = np.asarray(w_set, dtype=np.float64)
        return np.clip(w, -self.max_speed_mps, self.max_speed_mps)

    def loop_offset(self, w_set: npt.ArrayLike) -> FloatArray:
        """The part of the speed loop's command fixed by the set-point: ``(u_ff/w + K) * w_set``.

        The command is then ``clip(loop_offset - K * w, -1, 1)``; the physics computes the offset
        once per set-point change rather than every substep.
        """
        return (self.feed_forward_per_mps + self.loop_gain_per_mps) * self.clamp_targets(w_set)

    def command(self, w_set: npt.ArrayLike, w: npt.ArrayLike) -> FloatArray:
        """Speed loop: P on the speed error plus feed-forward, clipped to [-1, 1]."""
        u = self.loop_offset(w_set) - self.loop_gain_per_mps * np.asarray(w, dtype=np.float64)
        return np.clip(u, -1.0, 1.0)

    def drive_force(self, u: npt.ArrayLike, w: npt.ArrayLike) -> FloatArray:
        """Motor force at the wheel surface for command ``u`` at surface speed ``w`` (N)."""
        return self.stall_force_n * np.asarray(u, dtype=np.float64) - self.damping_n_per_mps * (
            np.asarray(w, dtype=np.float64)
        )

    def step_speed(
        self, w: npt.ArrayLike, u: npt.ArrayLike, ground_force: npt.ArrayLike, dt: float
    ) -> FloatArray:
        """The wheel's surface speed after ``dt`` under command ``u`` and the ground's reaction.

        ``m_w dw/dt = F_stall u - c w - F_ground``, back-EMF damping taken implicitly (backward
        Euler), so the update is stable for any ``dt``.
        """
        m = self.equivalent_mass_kg
        num = m * np.asarray(w, dtype=np.float64) + dt * (
            self.stall_force_n * np.asarray(u, dtype=np.float64)
            - np.asarray(ground_force, dtype=np.float64)
        )
        return np.asarray(num / (m + dt * self.damping_n_per_mps))


def robot_wheel_mobility(mass_kg: float, moment_kgm2: float, track_m: float) -> FloatArray:
    """How a longitudinal impulse at one wheel changes both wheels' contact speeds (1/kg, 2 x 2).

    Wheels [left, right] at +-track/2 on the transverse axis through the centre of mass. An
    impulse ``j`` (N s, along the heading) at the left wheel changes the left contact point's
    longitudinal speed by ``(1/m + (t/2)^2/I) j`` and the right one's by ``(1/m - (t/2)^2/I) j``.
    Lateral impulses at these points exert no torque, so they do not enter.
    """
    a = (track_m / 2.0) ** 2 / moment_kgm2
    inv_m = 1.0 / mass_kg
    return np.array([[inv_m + a, inv_m - a], [inv_m - a, inv_m + a]])


@dataclass(frozen=True, slots=True)
class WheelCoupling:
    """How a wheel, its motor, its speed loop and its losses enter the ground solver (one substep).

    The wheel is part of the solve. Its ground force is a friction-limited pivot joint between
    the robot's contact point and a *probe* body whose anchor moves along the heading as the
    wheel's surface does and carries the wheel's inertia, so pymunk's solver finds the ground
    force, the wheel's and the robot's new speeds together, with every other contact (a robot
    pushing, a wall), and caps the force at ``mu N``: the force then opposes the contact point's
    slip relative to the wheel, as Coulomb says, whatever else loads the robot.

    Per substep, with ``w`` the wheel's surface speed and ``F`` the ground force on the robot
    (the ground pushes the wheel back by as much), the wheel obeys its motor with the back-EMF
    ``c`` implicit: ``(m_w + dt c) w' = m_w w + dt F_stall u - dt F``. So in the solve the wheel
    is a mass ``d = m_w + dt c`` moving at its *free speed* ``(m_w w + dt F_stall u) / d`` when
    the step starts, and the solver's impulse ``-dt F`` brings it to ``w'``.

    The command. The proportional speed loop ``u = clip(off - K w')`` (``off = (u_ff/w + K)
    w_set``) is evaluated implicitly at the speed ``w'`` the wheel will reach, under the ground
    force of the previous substep: ``u = clip(off - K w_u)`` with
    ``(d + dt F_stall K) w_u = m_w w + dt F_stall off - dt F_prev``. Explicit (at ``w``) the
    loop multiplies a slipping wheel's speed error by ``1 - dt K F_stall / d = -1.3`` per step
    at K = 10 and oscillates; implicit it settles, and it is exact whenever the force is steady
    (a wheel skidding at ``mu N``, or cruising). A change of load reaches the loop one substep
    late (a digital loop's sample), and the lag's feedback, at most ``dt F_stall K / (d + dt
    F_stall K)`` = 0.70 per substep, dies out. The clip keeps a saturated motor exact.

    Losses (both zero-able): rolling resistance ``c_rr N`` (``N = m g / 2`` per wheel) and the
    drivetrain's Coulomb friction ``tau_f / r``, together ``loss_force_n``, both opposing the
    wheel's turn: the physics solves them with the contacts, as a friction-capped rotary
    constraint on the probe (static friction included), so the free speed does not include
    them.
    """

    solve_mass_kg: float  # m_w + dt c: the wheel in the solve
    wheel_mass_kg: float  # m_w
    drive_impulse_ns: float  # dt F_stall: impulse of a unit command in one substep
    loss_force_n: float  # c_rr N + tau_f / r: the losses' force at the wheel's surface
    loop_row: tuple[float, float, float]  # unclipped command = a_w w + a_off off + a_f F_prev

    @classmethod
    def build(cls, motor: WheelMotor, dt: float, loss_force_n: float = 0.0) -> WheelCoupling:
        m_w, f_s, k = motor.equivalent_mass_kg, motor.stall_force_n, motor.loop_gain_per_mps
        d = m_w + dt * motor.damping_n_per_mps
        d_u = d + dt * f_s * k
        # off - K w_u with w_u = (m_w w + dt F_stall off - dt F_prev) / d_u
        loop_row = (-k * m_w / d_u, 1.0 - k * dt * f_s / d_u, k * dt / d_u)
        return cls(
            solve_mass_kg=d,
            wheel_mass_kg=m_w,
            drive_impulse_ns=dt * f_s,
            loss_force_n=loss_force_n,
            loop_row=loop_row,
        )

    def command(self, w: float, offset: float, last_force: float) -> float:
        """The speed loop's command (in [-1, 1]) for a substep: see the class's docstring."""
        a_w, a_off, a_f = self.loop_row
        return min(max(a_w * w + a_off * offset + a_f * last_force, -1.0), 1.0)

    def free_speed(self, w: float, u: float) -> float:
        """The wheel's free speed (m/s) in one substep under command ``u``: after the drive,
        before the ground and the losses."""
        return (self.wheel_mass_kg * w + self.drive_impulse_ns * u) / self.solve_mass_kg
