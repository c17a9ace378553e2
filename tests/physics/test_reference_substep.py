"""The fast substep (a 16-row work array and constant matrices) against the plain reference.

:func:`~mirosot_sim.physics.robot.reference_substep` is one robot's substep written wheel by
wheel as the physics. Here the world's fast path is driven through a real match (and through
direct motor commands), and at every substep the reference is given the same inputs (the robot's
state row, its wheel speeds, its set-points or commands, and the solver's answer) and must give
the same outputs.

Tolerances. What the fast path hands to the solver (the probes' rows: the heading and the wheels'
free speeds) must match to 1e-12. What it computes from the solver's answer (the wheel's speed
is its probe's anchor speed, the force the speed it lost times its mass over dt) matches to
:data:`READBACK_N`, a few ulp of the terms involved; any error in the physics (a wrong mass,
mode or time factor) moves the force by 1e-4 N or more.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from mirosot_sim.config import default_config
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.physics import World
from mirosot_sim.physics.bodyio import OMEGA
from mirosot_sim.physics.robot import (
    PROBE_ARM_M,
    ReferenceSubstep,
    RobotFleet,
    reference_substep,
    wheel_loss_force,
)

FloatArray = npt.NDArray[np.float64]

CONFIG = default_config()
CONFIG_LOSS_N = wheel_loss_force(CONFIG)
MATCH_S = 12.0
SOLVER_INPUT_TOL = 1e-12
#: Resolution (N) of the force read-back: a wheel's force is ``d (free - w') / dt`` with speeds
#: up to 3 m/s and ``d / dt`` up to 43 kg/s: 64 ulp of 3 m/s times that.
READBACK_N = 64.0 * np.finfo(float).eps * 3.0 * 43.0


class SubstepComparison:
    """Wraps a world's substep halves; compares every robot's substep with the reference."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.fleet: RobotFleet = world.robots
        self.set_points: FloatArray | None = None
        self.commands: FloatArray | None = None
        fleet = self.fleet
        set_targets, set_commands = fleet.set_wheel_targets, fleet.set_motor_commands
        set_rows = fleet.set_wheel_target_rows

        def record_targets(targets: npt.ArrayLike) -> None:
            self.set_points, self.commands = np.array(targets, dtype=float), None
            set_targets(targets)

        def record_rows(rows: FloatArray) -> None:  # the match loop's: a row per side
            self.set_points, self.commands = np.array(rows, dtype=float).T, None
            set_rows(rows)

        def record_commands(commands: npt.ArrayLike) -> None:
            self.set_points, self.commands = None, np.array(commands, dtype=float)
            set_commands(commands)

        fleet.set_wheel_targets = record_targets  # type: ignore[method-assign]
        fleet.set_wheel_target_rows = record_rows  # type: ignore[method-assign]
        fleet.set_motor_commands = record_commands  # type: ignore[method-assign]
        fast_pre, fast_post = world._pre_step, world._post_step
        self.max_diff = {
            "solver input": 0.0,
            "force": 0.0,
            "load": 0.0,
            "command": 0.0,
            "wheel speed": 0.0,
        }
        self.max_readback_gap_n = 0.0
        self.traction: list[float] = []
        self.substeps = 0
        self.saturated = 0
        rows: FloatArray = np.zeros(0)
        wheels: FloatArray = np.zeros(0)
        forces: FloatArray = np.zeros(0)
        written: FloatArray = np.zeros(0)

        def pre_step() -> None:
            nonlocal rows, wheels, forces, written
            rows, wheels, forces = fleet.robot_rows, fleet.wheel_speeds, fleet.wheel_loads
            fast_pre()
            written = fleet.probe_rows

        def post_step() -> None:
            fast_post()
            self.compare(rows, wheels, forces, written, fleet.probe_rows)

        world._pre_step, world._post_step = pre_step, post_step

    def compare(
        self,
        rows: FloatArray,
        wheels: FloatArray,
        forces: FloatArray,
        written: FloatArray,
        after: FloatArray,
    ) -> None:
        fleet = self.fleet
        # the ground forces in the field frame: the longitudinal part depends on the heading at
        # the solve, which pymunk's overlap correction can turn (a contact's bias velocity)
        force, command, speed = fleet.wheel_forces_xy(), fleet.motor_commands, fleet.wheel_speeds
        load = fleet.wheel_loads
        for i in range(fleet.count):

            def solve(
                given: tuple[tuple[float, ...], ...], i: int = i
            ) -> Sequence[Sequence[float]]:
                # pymunk's answer to the fast path's rows; the reference's differ by < 1e-14
                # and get the same impulse: the same change of the probe's angular velocity
                out = after[i].copy()
                out[:, OMEGA] += np.array(given)[:, OMEGA] - written[i, :, OMEGA]
                return [list(row) for row in out]

            drive = {"set_points": self.set_points[i]} if self.set_points is not None else {}
            if self.commands is not None:
                drive = {"commands": self.commands[i]}
            ref = reference_substep(fleet, rows[i], wheels[i], forces[i], solve, **drive)
            self.record(ref, written[i], force[i], load[i], command[i], speed[i])
        self.substeps += 1

    def record(
        self,
        ref: ReferenceSubstep,
        written: FloatArray,
        force: FloatArray,
        load: FloatArray,
        command: FloatArray,
        speed: FloatArray,
    ) -> None:
        d = self.max_diff
        d["load"] = max(d["load"], _gap(ref.wheel_load_n, load))
        d["solver input"] = max(d["solver input"], _gap(ref.probe_rows, written))
        d["force"] = max(d["force"], _gap(ref.ground_force_xy_n, force))
        d["command"] = max(d["command"], _gap(ref.command, command))
        d["wheel speed"] = max(d["wheel speed"], _gap(ref.wheel_speed_mps, speed))
        for f, q in zip(ref.ground_force_n, ref.wheel_load_n, strict=True):  # the losses' part
            self.max_readback_gap_n = max(self.max_readback_gap_n, abs(q - f))
        self.traction.extend(ref.traction_used)
        self.saturated += sum(abs(u) == 1.0 for u in ref.command)


def _gap(a: object, b: FloatArray) -> float:
    return float(np.abs(np.asarray(a, dtype=float) - b).max())


def test_fast_substep_matches_the_reference_over_a_match() -> None:
    match = Match(load_scenario("scenarios/kickoff_3v3.yaml"), duration_s=MATCH_S)
    check = SubstepComparison(match.world)
    while match.world.time_s < MATCH_S - 1e-9:
        match.tick()
    assert check.substeps == round(MATCH_S * CONFIG.physics.physics_rate_hz)  # 2880
    d = check.max_diff
    assert d["solver input"] <= SOLVER_INPUT_TOL  # measured 8.9e-16
    assert d["force"] <= READBACK_N  # measured 4.7e-15 N; READBACK_N is 1.8e-12 N
    assert d["command"] <= READBACK_N  # measured 5.3e-15
    assert d["wheel speed"] <= READBACK_N  # measured 4.4e-16 m/s
    # What slowed the wheel is the ground's force along the heading (the probe's push) and the
    # losses' friction, which is at most the losses' force
    assert check.max_readback_gap_n <= CONFIG_LOSS_N * (1 + 1e-9)
    assert d["load"] <= READBACK_N
    # the speed loop is linear most of the time (tracking) and saturates in hard accelerations
    assert 0 < check.saturated < 0.1 * 12 * check.substeps
    # Traction: never above mu N (a circle: longitudinal and lateral together), and reached
    # (the wheel skids) in a good part of a match's wheel-substeps.
    traction = np.array(check.traction)
    assert traction.max() <= 1.0 + 1e-9
    assert np.mean(traction > 0.999) > 0.05  # measured 0.21


def test_fast_substep_matches_the_reference_under_direct_commands() -> None:
    world = World(CONFIG, ["home1", "away1"])
    world.place_robot("home1", -0.3, 0.0, 0.0)
    world.place_robot("away1", 0.3, 0.1, math.pi, vx=-0.5)
    check = SubstepComparison(world)
    schedule = [  # (substeps, commands [[home L, R], [away L, R]])
        (120, [[1.0, 1.0], [0.3, -0.2]]),  # full forward: the wheels skid, then grip
        (60, [[-1.0, 0.4], [1.5, 1.5]]),  # a hard turn; 1.5 is clipped to 1
        (60, [[0.0, 0.0], [-0.6, -0.6]]),
    ]
    for steps, commands in schedule:
        world.set_motor_commands(commands)
        for _ in range(steps):
            world.step()
    assert check.substeps == 240
    d = check.max_diff
    assert d["solver input"] <= SOLVER_INPUT_TOL
    assert d["force"] <= READBACK_N
    assert d["load"] <= READBACK_N
    assert check.max_readback_gap_n <= CONFIG_LOSS_N * (1 + 1e-9)
    assert d["command"] == 0.0  # direct: the command given, clipped
    assert d["wheel speed"] <= READBACK_N
    assert max(check.traction) <= 1.0 + 1e-9
    assert max(check.traction) > 0.999  # a full command from rest asks for more than mu N


def test_reference_wheel_physics_in_one_gripping_step() -> None:
    """The reference on its own: a robot at rest, both wheels asked for 1 m/s, a solver that
    makes them grip. The drive's impulse splits between wheel and robot by their masses."""
    fleet = RobotFleet(CONFIG, 1)
    m, c = fleet.motor, fleet.coupling
    dt = fleet.dt
    half_mass = fleet.mass / 2.0  # both wheels alike: no yaw, half the robot each

    def grip(rows: tuple[tuple[float, ...], ...]) -> list[list[float]]:
        # the wheel (mass d_s, at its free speed) and the robot's contact point (at rest) meet
        out = []
        for row in rows:
            free = -row[OMEGA] * PROBE_ARM_M
            v = c.solve_mass_kg * free / (c.solve_mass_kg + half_mass)
            impulse = half_mass * v
            out.append([row[0], 0.0, 0.0, -impulse / fleet.probe_mass, 0.0, -v / PROBE_ARM_M])
        return out

    ref = reference_substep(fleet, [0.0] * 6, [0.0, 0.0], [0.0, 0.0], grip, set_points=[1.0, 1.0])
    # the loop's command at 1 m/s from rest: 10.3 (u_ff + K) less what the wheel would gain,
    # beyond 1: the motor saturates
    assert ref.command == (1.0, 1.0)
    free = dt * m.stall_force_n / c.solve_mass_kg  # 0.231 m/s (the losses act in the solve)
    assert ref.free_speed_mps[0] == ref.free_speed_mps[1]
    assert abs(ref.free_speed_mps[0] - free) < 1e-15
    v = c.solve_mass_kg * free / (c.solve_mass_kg + half_mass)  # 0.0353 m/s
    assert abs(ref.wheel_speed_mps[0] - v) < 1e-15
    assert abs(ref.wheel_load_n[0] - half_mass * v / dt) < READBACK_N  # 2.54 N: beyond mu N
    assert abs(ref.ground_force_n[0] - half_mass * v / dt) < READBACK_N
    assert abs(ref.body_force_n[0] - fleet.mass * v / dt) < 2 * READBACK_N
    assert ref.body_torque_nm == 0.0
    assert ref.traction_used[0] > 1.0  # this solver ignored the cap: the reference shows it
