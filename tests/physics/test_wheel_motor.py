"""The DC motor, speed loop and the wheel coupling of control/motor.py (pure numpy)."""

from __future__ import annotations

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.control.motor import WheelCoupling, WheelMotor, robot_wheel_mobility
from mirosot_sim.physics.robot import robot_moment

CONFIG = default_config()
MOTOR = WheelMotor.from_config(CONFIG.motor, CONFIG.robot)
MASS = CONFIG.robot.mass_kg
MOMENT = robot_moment(MASS, CONFIG.robot.size_m)
TRACK = CONFIG.robot.wheel_track_m
DT = CONFIG.physics.physics_dt_s


def test_motor_seen_at_the_wheel_surface() -> None:
    # 0.06 N m at a 2 cm wheel: 3 N stall; 150 rad/s: 3 m/s no-load; 2e-5 kg m^2: 0.05 kg.
    assert MOTOR.stall_force_n == pytest.approx(3.0)
    assert MOTOR.no_load_speed_mps == pytest.approx(3.0)
    assert MOTOR.equivalent_mass_kg == pytest.approx(0.05)
    assert MOTOR.damping_n_per_mps == pytest.approx(1.0)
    # Torque-speed line: full stall force at rest, none at no-load speed, half at half speed.
    assert MOTOR.drive_force(1.0, 0.0) == pytest.approx(3.0)
    assert MOTOR.drive_force(1.0, 3.0) == pytest.approx(0.0)
    assert MOTOR.drive_force(1.0, 1.5) == pytest.approx(1.5)
    assert MOTOR.drive_force(-1.0, 0.0) == pytest.approx(-3.0)


def test_speed_loop_feed_forward_holds_a_free_wheel_at_its_set_point() -> None:
    w_set = np.array([-2.0, -0.5, 0.0, 1.0, 2.4])
    u = MOTOR.command(w_set, w_set)
    # At the set-point the command is the no-load steady state: no force on a free wheel.
    assert np.allclose(u, w_set / 3.0)
    assert np.allclose(MOTOR.drive_force(u, w_set), 0.0)
    # 0.05 m/s below the set-point: K * 0.05 more command (K per m/s), clipped to +-1.
    k = MOTOR.loop_gain_per_mps
    assert MOTOR.command(1.0, 0.95) == pytest.approx(min(1.0, 1.0 / 3.0 + 0.05 * k))
    assert MOTOR.command(2.5, 0.0) == pytest.approx(1.0)
    assert MOTOR.command(-2.5, 0.0) == pytest.approx(-1.0)
    # Set-points beyond the robot's 2.5 m/s are clamped.
    assert MOTOR.command(10.0, 2.5) == pytest.approx(2.5 / 3.0)


def test_free_wheel_spins_up_to_no_load_speed_stably_at_any_step() -> None:
    for dt in (DT, 0.1, 1.0):  # backward Euler on the back-EMF: no overshoot even at 1 s steps
        w = np.zeros(1)
        for _ in range(int(2.0 / dt) + 200):
            w = MOTOR.step_speed(w, 1.0, 0.0, dt)
            assert w[0] <= MOTOR.no_load_speed_mps + 1e-12
        assert w[0] == pytest.approx(MOTOR.no_load_speed_mps, rel=1e-3)


def test_mobility_of_a_cube_robot_at_its_wheels() -> None:
    k = robot_wheel_mobility(MASS, MOMENT, TRACK)
    # Common mode: half the mass per wheel; differential mode: 2 I / t^2 per wheel.
    common = k @ np.array([1.0, 1.0])
    diff = k @ np.array([-1.0, 1.0])
    assert common == pytest.approx(np.full(2, 2.0 / MASS))
    assert diff == pytest.approx(np.array([-1.0, 1.0]) * TRACK**2 / (2.0 * MOMENT))


def _loop_step(c: WheelCoupling, w: float, off: float, force: float) -> tuple[float, float]:
    """One substep of a wheel under its speed loop at a known ground force (the same as the
    substep before): the command, the free speed, then the ground's impulse."""
    u = c.command(w, off, force)
    return c.free_speed(w, u) - DT * force / c.solve_mass_kg, u


def test_implicit_speed_loop_holds_a_slipping_wheel_where_the_explicit_loop_oscillates() -> None:
    """A wheel slipping at a constant ground force mu N (robot against a wall), set-point 1 m/s.

    Explicit, the loop multiplies the speed error by 1 - dt K F_stall / (m_w + dt c) = -1.3 per
    step at K = 10; implicit (evaluated at the speed the wheel reaches) it settles at the P
    loop's steady state under load, w = (F_stall off - F) / (F_stall K + c).
    """
    c = WheelCoupling.build(MOTOR, DT)  # no losses
    k, f = MOTOR.loop_gain_per_mps, 1.342
    assert 1.0 - DT * k * 3.0 / (0.05 + DT * 1.0) < -1.0
    off = float(MOTOR.loop_offset(1.0))
    w_exp = w_imp = 0.0
    tail_exp, tail_imp, modes = [], [], []
    for n in range(240):
        u = MOTOR.command(1.0, w_exp)
        w_exp = float(MOTOR.step_speed(w_exp, u, f, DT))
        w_imp, u = _loop_step(c, w_imp, off, f)
        modes.append(abs(u) == 1.0)
        if n >= 200:
            tail_exp.append(w_exp)
            tail_imp.append(w_imp)
    assert np.ptp(tail_exp) > 0.03  # a limit cycle of several cm/s
    assert np.ptp(tail_imp) < 1e-9
    steady = (3.0 * off - f) / (3.0 * k + MOTOR.damping_n_per_mps)
    assert tail_imp[-1] == pytest.approx(steady)
    assert 0.9 < steady < 1.0  # the P loop's droop under load: 4 cm/s
    assert modes[0] and not modes[-1]  # saturated from rest, linear when it holds


def test_the_loop_is_implicit_at_an_unchanged_force() -> None:
    """Unsaturated, the command u and the wheel's new speed w' satisfy u = off - K w' exactly
    when the force is last substep's: the implicit loop."""
    c = WheelCoupling.build(MOTOR, DT)
    k = MOTOR.loop_gain_per_mps
    for w, w_set, force in [(0.5, 0.55, 0.2), (1.0, 0.98, -0.4), (-0.3, -0.31, 0.05)]:
        off = float(MOTOR.loop_offset(w_set))
        w_new, raw = _loop_step(c, w, off, force)
        assert abs(raw) < 1.0  # linear
        assert raw == pytest.approx(off - k * w_new, abs=1e-12)
        # and the wheel obeys its motor: (m_w + dt c) w' = m_w w + dt (F_stall u - F)
        lhs = c.solve_mass_kg * w_new
        rhs = MOTOR.equivalent_mass_kg * w + DT * (MOTOR.stall_force_n * raw - force)
        assert lhs == pytest.approx(rhs, abs=1e-12)
