"""Robots pushing robots: Coulomb at every wheel whatever loads it (issue: contacts that obey
Coulomb), against the forces derived by hand.

Each wheel's ground force is at most mu N (N = m g / 2) and, while the wheel slips, is mu N in
the half-plane opposite its slip (``dot(wheel_force, wheel_slip) <= 0``). The wheel is inside
pymunk's solve (see ``physics/robot.py``), so this holds with a robot pushing as without.
Every substep of every test here is checked for it.
"""

from __future__ import annotations

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.config.schema import Config
from mirosot_sim.physics import World
from mirosot_sim.physics.robot import wheel_loss_force

CONFIG = default_config()
RC, MC = CONFIG.robot, CONFIG.motor
DT = CONFIG.physics.physics_dt_s
MU_N = RC.ground_friction * RC.mass_kg * CONFIG.physics.gravity_mps2 / 2  # 1.342 N per wheel
DAMPING = MC.stall_torque_nm / (RC.wheel_radius_m**2 * MC.no_load_speed_rad_s)  # c, 1 N/(m/s)
WHEEL_MASS = MC.wheel_inertia_kgm2 / RC.wheel_radius_m**2  # m_w, 0.05 kg
LOSS = wheel_loss_force(CONFIG)  # 0.144 N per wheel: rolling resistance and drivetrain friction
Y = 0.35  # a lane clear of the goals


#: A wheel slips when its contact point moves faster than this (m/s) relative to the wheel:
#: pymunk's iterative solver leaves gripping contacts a residual of up to 1.6 mm/s (measured
#: over a 600 s match, forces 0.5-0.98 mu N: static friction with the solver's error).
SLIPPING_MPS = 2e-3


class Coulomb:
    """Checks every substep of a world: no wheel's force above mu N; a slipping wheel's force
    mu N and none along its slip."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.max_force_ratio = 0.0
        self.max_along_slip = 0.0  # largest dot(force, slip) / (|force| |slip|) while slipping
        self.min_slipping_force_ratio = 1.0  # smallest |force| / mu N while slipping
        self.weak = 0  # slipping wheel-steps whose force is below 0.99 mu N
        self.slipping = 0
        post = world._post_step

        def checked() -> None:
            post()
            s = world.snapshot()
            force, slip = s.wheel_force, s.wheel_slip
            f, v = np.linalg.norm(force, axis=-1), np.linalg.norm(slip, axis=-1)
            self.max_force_ratio = max(self.max_force_ratio, float(f.max()) / MU_N)
            moving = v > SLIPPING_MPS
            self.slipping += int(moving.sum())
            if moving.any():
                cos = (force * slip).sum(-1)[moving] / (v[moving] * np.maximum(f[moving], 1e-12))
                self.max_along_slip = max(self.max_along_slip, float(cos.max()))
                ratio = float(f[moving].min()) / MU_N
                self.min_slipping_force_ratio = min(self.min_slipping_force_ratio, ratio)
                self.weak += int((f[moving] < 0.99 * MU_N).sum())

        world._post_step = checked

    def assert_held(self, weak_share: float = 0.0) -> None:
        """``weak_share``: the share of slipping wheel-steps allowed a force below 0.99 mu N
        (the solver's iterations stop short of it now and then in a crowd: 3 of 217,797 over a
        full match, at 3-4.5 mm/s)."""
        assert self.max_force_ratio <= 1.0 + 1e-9
        assert self.max_along_slip <= 0.0
        assert self.weak <= weak_share * self.slipping
        assert self.slipping > 0


def pair(x: float = -0.65, v: float = 0.0, config: Config = CONFIG) -> World:
    """home1 behind home2, touching, both facing +x at speed ``v``, wheels rolling."""
    world = World(config, ["home1", "home2"])
    world.place_robot("home1", x, Y, 0.0, vx=v)
    world.place_robot("home2", x + RC.size_m + 0.0005, Y, 0.0, vx=v)
    world.place_ball(0.0, -0.5)
    return world


def test_full_throttle_pusher_drives_an_unpowered_robot_at_the_hand_derived_speed() -> None:
    """The pusher's wheels slip at mu N; the unpowered robot's roll, each held back by the
    motor's back-EMF c v (a shorted motor: command 0) and the losses. Steady state:
    2 mu N = 2 (c v + F_loss), v = (mu N - F_loss) / c = 1.198 m/s, approached with the rate
    2 c / (2 m + 2 m_w) (the pusher's spinning wheels do not share the pair's inertia)."""
    world = pair()
    check = Coulomb(world)
    world.set_motor_commands([[1.0, 1.0], [0.0, 0.0]])
    speeds = []
    for _ in range(round(1.0 / DT)):
        world.step()
        speeds.append(world.snapshot().robot_velocity[1, 0])
    v = np.array(speeds)
    a = np.diff(v) / DT
    late = slice(round(0.3 / DT), None)  # past the start, the pair moves as one body
    slope, intercept = np.polyfit(v[1:][late], a[late], 1)
    hand = (MU_N - LOSS) / DAMPING
    assert -intercept / slope == pytest.approx(hand, rel=0.05)  # the old physics: 10% short
    assert -slope == pytest.approx(2 * DAMPING / (2 * RC.mass_kg + 2 * WHEEL_MASS), rel=0.05)
    s = world.snapshot()
    assert s.wheel_speed[0].min() > s.robot_velocity[0, 0] + 0.1  # the pusher's wheels spin
    assert s.wheel_force[0, :, 0] == pytest.approx([MU_N, MU_N], rel=1e-6)
    check.assert_held()


def test_full_throttle_pusher_and_a_braking_robot_tie() -> None:
    """From rest: the pusher (its loop at 2.5 m/s: full throttle) pushes with 2 mu N, the braking
    robot (its loop at 0) resists with as much once its loop has built up (a proportional loop
    resists only with a speed error: its wheels turn at the droop (mu N - F_loss) /
    (F_stall K + c), 3.9 cm/s). Then no net force: the pair keeps the little speed the start
    gave it (Newton) and nothing shoves it faster (the old physics: 0.10 m/s)."""
    world = pair()
    check = Coulomb(world)
    world.set_wheel_targets([[2.5, 2.5], [0.0, 0.0]])
    for _ in range(30):
        world.step_tick()
    v0 = world.snapshot().robot_velocity[1, 0]
    for _ in range(60):
        world.step_tick()
    s = world.snapshot()
    stall = MC.stall_torque_nm / RC.wheel_radius_m
    droop = (MU_N - LOSS) / (stall * MC.speed_loop_gain + DAMPING)
    assert s.wheel_speed[1] == pytest.approx([droop, droop], rel=0.02)
    assert s.robot_velocity[1, 0] == pytest.approx(v0, abs=1e-6)  # no net force: a tie
    assert 0.0 < v0 < 0.05  # measured 0.045 m/s
    assert s.wheel_speed[0].min() > 1.0  # spinning on the spot
    assert s.wheel_force[0, :, 0] == pytest.approx([MU_N, MU_N], rel=1e-6)
    assert s.wheel_force[1, :, 0] == pytest.approx([-MU_N, -MU_N], rel=1e-6)
    check.assert_held()


def test_a_moving_pair_decelerates_as_the_forces_say_and_stops() -> None:
    """A pair at 0.8 m/s. Pusher at full throttle against a braking robot: +2 mu N and -2 mu N,
    no net force, the pair keeps its speed (Newton). Then the pusher brakes too: four wheels at
    -mu N decelerate the pair at mu g; it stops and stays."""
    world = pair(v=0.8)
    check = Coulomb(world)
    world.set_wheel_targets([[2.5, 2.5], [0.0, 0.0]])
    for _ in range(6):  # 0.1 s for the wheels to reach their limits
        world.step_tick()
    v0, t0 = world.snapshot().robot_velocity[1, 0], world.time_s
    for _ in range(30):
        world.step_tick()
    v1 = world.snapshot().robot_velocity[1, 0]
    assert v1 == pytest.approx(v0, abs=0.01)  # measured within 1e-4 m/s over 0.5 s
    assert v0 > 0.6
    world.set_wheel_targets([[0.0, 0.0], [0.0, 0.0]])
    for _ in range(3):  # both loops saturate braking within a substep or two
        world.step()
    va, ta = world.snapshot().robot_velocity[1, 0], world.time_s
    for _ in range(24):
        world.step()
    vb, tb = world.snapshot().robot_velocity[1, 0], world.time_s
    mu_g = RC.ground_friction * CONFIG.physics.gravity_mps2
    assert (vb - va) / (tb - ta) == pytest.approx(-mu_g, rel=0.03)
    for _ in range(60):
        world.step_tick()
    s = world.snapshot()
    assert np.abs(s.robot_velocity[:, 0]).max() < 1e-3
    x = s.robot_pose[1, 0]
    for _ in range(60):
        world.step_tick()
    assert abs(world.snapshot().robot_pose[1, 0] - x) < 1e-4  # stays stopped
    assert t0 < ta
    check.assert_held()


def match_coulomb(seconds: float) -> Coulomb:
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    match = Match(load_scenario("scenarios/kickoff_3v3.yaml"), seed=1, duration_s=seconds)
    check = Coulomb(match.world)
    while not match.done:
        match.tick()
    return check


def test_coulomb_holds_at_every_wheel_substep_of_a_match() -> None:
    """20 s of a default match (robots meet, push, hit walls): 4800 substeps x 12 wheels."""
    check = match_coulomb(20.0)
    check.assert_held()
    assert check.slipping > 2000  # measured about 4900 slipping wheel-steps


@pytest.mark.slow
def test_coulomb_holds_at_every_wheel_substep_of_a_full_match() -> None:
    check = match_coulomb(600.0)
    check.assert_held(weak_share=1e-4)  # measured 3 in 217,797
