"""Robots on their wheels: traction-limited acceleration, turning grip, speed loops, wheel slip,
and the losses (rolling resistance, drivetrain friction).

Paper Eq. 17: a wheel's ground force is at most mu N with N = m g / 2, so a robot accelerates at
most at mu g (4.47 m/s^2 with mu = 0.456) and turns on a radius rho without sliding only below
sqrt(mu g rho). The ideal drive's figures are tested without losses (``LOSSLESS``); the losses'
own figures with the default config.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.config.schema import Config
from mirosot_sim.physics import World
from mirosot_sim.physics.robot import wheel_loss_force

CONFIG = default_config()
LOSSLESS = dataclasses.replace(
    CONFIG,
    robot=dataclasses.replace(CONFIG.robot, rolling_resistance=0.0),
    motor=dataclasses.replace(CONFIG.motor, drivetrain_friction_nm=0.0),
)
MU_G = CONFIG.robot.ground_friction * CONFIG.physics.gravity_mps2  # 4.47 m/s^2
TRACK = CONFIG.robot.wheel_track_m
DT = CONFIG.physics.physics_dt_s


def one_robot(config: Config = CONFIG, x: float = -0.6, theta: float = 0.0) -> World:
    world = World(config, ["home1"])
    world.place_robot("home1", x, 0.0, theta)
    world.place_ball(0.0, 0.5)
    return world


def accelerations(world: World, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Forward acceleration (m/s^2) and wheel longitudinal slip (m/s) after each step."""
    acc, slip = [], []
    v = world.snapshot().robot_velocity[0, 0]
    for _ in range(steps):
        world.step()
        s = world.snapshot()
        acc.append((s.robot_velocity[0, 0] - v) / DT)
        slip.append(s.wheel_slip[0, :, 0].copy())
        v = s.robot_velocity[0, 0]
    return np.array(acc), np.array(slip)


def test_full_throttle_from_rest_is_traction_limited() -> None:
    """Default motor: stall force 3 N per wheel > mu m g / 2 = 1.34 N, so the wheels spin."""
    world = one_robot(LOSSLESS)
    world.set_motor_commands([[1.0, 1.0]])
    acc, slip = accelerations(world, 60)  # 0.25 s
    assert acc.max() <= 1.02 * MU_G
    assert acc.max() >= 0.8 * MU_G
    assert acc[:40].min() >= 0.99 * MU_G  # at mu g the whole time the wheels slip
    assert world.robots.ground_forces == pytest.approx(
        np.full((1, 2), world.robots.wheel_force_limit_n)
    )
    assert slip[10].max() < -0.5  # wheels 0.5 m/s faster than the ground under them
    s = world.snapshot()
    assert s.wheel_speed[0].min() > s.robot_velocity[0, 0] + 0.5


def test_full_throttle_through_the_speed_loop_is_traction_limited() -> None:
    world = one_robot()
    world.set_wheel_targets([[2.5, 2.5]])
    acc, _ = accelerations(world, 60)
    assert 0.8 * MU_G <= acc.max() <= 1.02 * MU_G


def test_a_weak_motor_accelerates_below_mu_g_without_slipping() -> None:
    """Stall force 1 N per wheel < 1.34 N: motor-limited, a = 2 F / (m + 2 m_w) at most."""
    motor = dataclasses.replace(LOSSLESS.motor, stall_torque_nm=0.02)
    world = one_robot(dataclasses.replace(LOSSLESS, motor=motor))
    world.set_motor_commands([[1.0, 1.0]])
    acc, slip = accelerations(world, 60)
    bound = 2 * 1.0 / (CONFIG.robot.mass_kg + 2 * 0.05)  # 2.86 m/s^2
    assert acc.max() <= bound * 1.001
    assert acc.max() >= 0.95 * bound
    assert np.abs(slip).max() < 1e-3


def test_speed_loop_reaches_and_holds_its_set_points() -> None:
    world = one_robot(LOSSLESS)
    world.set_wheel_targets([[1.0, 1.0]])
    for _ in range(60):  # 1 s
        world.step_tick()
    s = world.snapshot()
    assert s.robot_velocity[0, 0] == pytest.approx(1.0, abs=1e-3)
    assert s.wheel_speed[0] == pytest.approx([1.0, 1.0], abs=1e-3)
    assert np.abs(s.wheel_slip[0]).max() < 1e-4
    # A spin on the spot: wheels at -+0.33 m/s give omega = 0.66 / 0.066 = 10 rad/s.
    world.set_wheel_targets([[-0.33, 0.33]])
    for _ in range(60):
        world.step_tick()
    s = world.snapshot()
    assert s.robot_velocity[0, 2] == pytest.approx(10.0, abs=0.02)
    assert np.hypot(*s.robot_velocity[0, :2]) < 1e-3


def test_braking_is_traction_limited_too() -> None:
    world = World(CONFIG, ["home1"])
    world.place_robot("home1", -0.6, 0.0, 0.0, vx=1.5)
    world.place_ball(0.0, 0.5)
    world.set_wheel_targets([[0.0, 0.0]])
    acc, _ = accelerations(world, 240)
    assert acc.min() >= -1.02 * MU_G
    assert acc.min() <= -0.8 * MU_G
    assert abs(world.snapshot().robot_velocity[0, 0]) < 1e-3


def run_turn(speed: float, radius: float, ticks: int = 40) -> float:
    """Largest lateral slip (m/s) of a robot driving a circle, placed already on it."""
    world = World(CONFIG, ["home1"])
    world.place_ball(0.6, 0.5)
    world.place_robot("home1", 0.0, -radius, 0.0, vx=speed, omega=speed / radius)
    k = TRACK / (2.0 * radius)
    world.set_wheel_targets([[speed * (1.0 - k), speed * (1.0 + k)]])
    lateral = 0.0
    for _ in range(ticks):
        world.step_tick()
        lateral = max(lateral, float(np.abs(world.snapshot().wheel_slip[0, :, 1]).max()))
    return lateral


@pytest.mark.parametrize("radius", [0.15, 0.3])
def test_turn_grips_below_and_slides_above_the_friction_limit(radius: float) -> None:
    critical = math.sqrt(MU_G * radius)  # 0.82 and 1.16 m/s
    assert run_turn(0.8 * critical, radius) < 0.01
    assert run_turn(1.2 * critical, radius) > 0.05


def test_placed_moving_robot_rolls_on_at_its_speed() -> None:
    world = World(LOSSLESS, ["home1"])
    world.place_ball(0.6, 0.5)
    world.place_robot("home1", 0.0, 0.0, math.pi / 2, vx=0.0, vy=0.8, omega=0.0)
    s = world.snapshot()
    assert s.wheel_speed[0] == pytest.approx([0.8, 0.8])
    world.set_wheel_targets([[0.8, 0.8]])
    world.step_tick()
    s = world.snapshot()
    assert s.robot_velocity[0, 1] == pytest.approx(0.8, abs=1e-6)
    assert np.abs(s.wheel_slip).max() < 1e-6


def test_a_coasting_robot_stops_where_its_losses_say() -> None:
    """Placed at 1 m/s, motors off (command 0: shorted, back-EMF c per wheel), wheels rolling:
    (m + 2 m_w) dv/dt = -2 c v - 2 F_loss, so it stops after
    x = (M / 2c) (v0 - (F_loss / c) ln(1 + c v0 / F_loss)), M = m + 2 m_w (0.245 m). Without
    losses it would only creep to a stop exponentially, 0.35 m away. The physics' step (the
    back-EMF implicit: each wheel is m_w + dt c in the solve) gives 0.249 m, 1.4% more; the
    same step written out here gives it to 1e-4."""
    world = World(CONFIG, ["home1"])
    world.place_ball(0.6, -0.5)
    world.place_robot("home1", -0.5, 0.3, 0.0, vx=1.0)
    world.set_motor_commands([[0.0, 0.0]])
    for _ in range(120):  # 2 s
        world.step_tick()
    s = world.snapshot()
    c = CONFIG.motor.stall_torque_nm / (CONFIG.robot.wheel_radius_m**2 * 150.0)
    m_w = CONFIG.motor.wheel_inertia_kgm2 / CONFIG.robot.wheel_radius_m**2
    loss = wheel_loss_force(CONFIG)
    mass = CONFIG.robot.mass_kg + 2 * m_w
    distance = mass / (2 * c) * (1.0 - loss / c * math.log(1.0 + c / loss))
    assert s.robot_pose[0, 0] + 0.5 == pytest.approx(distance, rel=0.02)
    half, v, stepwise = CONFIG.robot.mass_kg / 2, 1.0, 0.0
    while v > 0.0:  # a wheel and half the robot moving as one, the friction's impulse out
        stepwise += v * DT
        v = max(((m_w + half) * v - DT * loss) / (half + m_w + DT * c), 0.0)
    assert s.robot_pose[0, 0] + 0.5 == pytest.approx(stepwise, rel=1e-4)
    assert np.abs(s.robot_velocity[0]).max() < 1e-9
    assert np.abs(s.wheel_speed[0]).max() < 1e-9  # held by the friction, not creeping


def test_speed_loop_droops_by_the_losses_over_its_stiffness() -> None:
    """With losses a proportional loop holds a cruising robot short of its set-point by
    F_loss / (F_stall K + c) per wheel: 4.6 mm/s at 1 m/s."""
    world = one_robot()
    world.set_wheel_targets([[1.0, 1.0]])
    for _ in range(60):
        world.step_tick()
    stall = CONFIG.motor.stall_torque_nm / CONFIG.robot.wheel_radius_m
    c = stall / 3.0
    droop = wheel_loss_force(CONFIG) / (stall * CONFIG.motor.speed_loop_gain + c)
    assert world.snapshot().robot_velocity[0, 0] == pytest.approx(1.0 - droop, abs=1e-5)


def test_a_spin_on_the_spot_stays_on_the_spot() -> None:
    """Symmetric wheel commands, -+0.5 m/s from rest for 2 s and back to rest: the centre does
    not drift (measured 0.2 micrometres)."""
    world = one_robot(x=0.0)
    x0 = world.snapshot().robot_pose[0, :2].copy()
    world.set_wheel_targets([[-0.5, 0.5]])
    for _ in range(120):
        world.step_tick()
    world.set_wheel_targets([[0.0, 0.0]])
    for _ in range(60):
        world.step_tick()
    s = world.snapshot()
    assert np.hypot(*(s.robot_pose[0, :2] - x0)) < 1e-5
    assert abs(s.robot_velocity[0, 2]) < 1e-3
