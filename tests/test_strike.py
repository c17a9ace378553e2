"""The strike package (``mirosot_sim.strike``): below ``strategy`` and ``match``, its two state
machines' phases, and the one test of a robot pinned facing a wall that both the pilot and the
default team use."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.field import Field
from mirosot_sim.match.pilot import Motion, Pilot, PilotStats, PoseExecutor, RobotScene
from mirosot_sim.planning import AvoidedPlan
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import PlanTo
from mirosot_sim.strategy.default import _facing_a_wall
from mirosot_sim.strike import Contact, Detour, Phase, RunIn, Strike, facing_a_wall
from mirosot_sim.strike.approach import RUN_IN_M
from mirosot_sim.strike.model import contact_offset, hit_speed_for
from mirosot_sim.strike.phases import STRIKE_FOLLOW_THROUGH_M

CONFIG = default_config()
FIELD = Field(CONFIG.field)
STRIKE = Path(__file__).resolve().parents[1] / "mirosot_sim" / "strike"
#: What the strike may import of the package: what lies below the strategies.
BELOW = ("geometry", "config", "field", "planning", "control", "physics.snapshot", "strike")


def robot(x: float, y: float, theta: float, speed: float = 0.0) -> RobotView:
    return RobotView("home2", x, y, theta, speed * math.cos(theta), speed * math.sin(theta), 0.0)


def test_the_strike_imports_nothing_above_it() -> None:
    """Strategies and the match use the strike; it uses neither (nor the physics' world)."""
    found = []
    for path in sorted(STRIKE.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            for name in names:
                if name.startswith("mirosot_sim"):
                    inner = name.removeprefix("mirosot_sim").lstrip(".")
                    found.append(inner)
                    assert any(inner == b or inner.startswith(b + ".") for b in BELOW), (
                        path.name,
                        name,
                    )
    assert "strike.model" in found  # the scan does see the package's imports


def test_the_strikes_phases_orbit_line_up_strike_struck() -> None:
    """In front of the ball a robot orbits; on the run-up side it lines up; behind the ball,
    in line and facing the aim, it strikes; a touch then is the hit, one while going round the
    ball a brush."""
    ball, aim = (0.0, 0.0), (0.7, 0.0)
    d = contact_offset(CONFIG)

    def hit(strike: Strike, r: RobotView) -> Contact | Detour:
        return strike.hit(ball, aim, 1.0, CONFIG, FIELD, r, (0.0, 0.0))

    strike = Strike()
    assert strike.phase is Phase.IDLE
    orbit = hit(strike, robot(0.3, 0.0, math.pi))
    assert isinstance(orbit, Detour) and orbit.theta is None and strike.phase is Phase.ORBIT
    assert not strike.touched() and strike.phase is Phase.ORBIT  # brushed on the way round
    line_up = hit(strike, robot(-0.3, 0.1, math.pi / 2))
    assert isinstance(line_up, Detour) and line_up.theta == 0.0
    assert strike.phase is Phase.LINE_UP
    contact = hit(strike, robot(-0.3, 0.0, 0.0))
    assert isinstance(contact, Contact) and strike.phase is Phase.STRIKE and strike.striking
    assert contact.x == pytest.approx(-d) and contact.speed_mps == hit_speed_for(1.0, CONFIG)
    assert strike.touched() and strike.phase is Phase.STRUCK


def test_the_run_ins_phases_plan_run_in_past_and_direct() -> None:
    """A robot far behind the contact point and off the line plans to the run-in point; on
    the line it runs straight at the hit speed; beyond the follow-through it stops. A new
    strike from close behind and off the line is planned to the contact point itself."""
    x, y, theta, vs = 0.0, 0.0, 0.0, 1.0
    run_in = RunIn()
    assert run_in.step((-0.4, 0.1, 0.0), x, y, theta, vs, False) is Phase.PLAN
    assert run_in.target == pytest.approx((-RUN_IN_M, 0.0))
    assert run_in.step((-0.08, 0.0, 0.0), x, y, theta, vs, False) is Phase.RUN_IN
    assert run_in.running and run_in.command == pytest.approx((vs, 0.0))
    beyond = STRIKE_FOLLOW_THROUGH_M + 0.01
    assert run_in.step((beyond, 0.0, 0.0), x, y, theta, vs, False) is Phase.PAST
    run_in.clear()
    assert run_in.phase is Phase.IDLE and not run_in.running
    assert run_in.step((-0.1, 0.03, 0.3), x, y, theta, vs, False) is Phase.DIRECT
    # the same strike stays direct while its contact point stays put
    assert run_in.step((-0.05, 0.02, 0.2), x + 0.01, y, theta, vs, False) is Phase.DIRECT


@pytest.mark.parametrize(
    ("y", "heading_deg", "pinned"),
    [(-0.60, -70.0, True), (-0.60, 110.0, False), (-0.50, -70.0, False)],
)
def test_a_robot_facing_a_wall_it_touches_is_pinned_for_the_pilot_and_the_team(
    y: float, heading_deg: float, pinned: bool
) -> None:
    """Seen in a full match: a field player at the side wall (centre 5 cm from it, within its
    half diagonal of 5.3 cm) facing 70 degrees into it pushed a stuck ball on its wheels for
    10 s: it could neither go on nor turn, and the referee gave a free ball. A robot that
    faces a wall it touches is pinned; facing away, or clear of the wall, it is not. One test
    (``strike.facing_a_wall``): the default team's (it strikes from a run-up instead of
    pushing) and the pilot's pose controller's (it backs off) are it."""
    theta = math.radians(heading_deg)
    reach = CONFIG.robot.size_m * math.sqrt(2.0) / 2.0
    assert facing_a_wall(FIELD, 0.50, y, theta, reach) is pinned
    assert facing_a_wall(FIELD, 0.50, y, theta, reach, backs_off=True) is pinned
    r = RobotView("away2", 0.50, y, theta, 0.0, 0.0, 0.0)
    v = TeamView(0.0, "away", (r,), (), np.array([0.57, -0.63]), np.zeros(2), FIELD, CONFIG)
    assert _facing_a_wall(v, r) is pinned
    assert PoseExecutor(CONFIG, FIELD, Motion(CONFIG)).into_wall((0.50, y, theta)) is pinned


def test_a_robot_along_a_wall_it_touches_does_not_push_but_has_nothing_to_back_off_from() -> None:
    """A robot alongside the side wall, its centre nearer it than its half diagonal, heading
    along it: a step either way keeps it that near, so the team does not push on its wheels
    there, but the pose controller has nothing to back off from (``backs_off``)."""
    reach = CONFIG.robot.size_m * math.sqrt(2.0) / 2.0
    y = -FIELD.half_width + reach - 0.002
    for theta in (0.0, math.pi):
        assert facing_a_wall(FIELD, 0.3, y, theta, reach)
        assert not facing_a_wall(FIELD, 0.3, y, theta, reach, backs_off=True)
    assert facing_a_wall(FIELD, 0.3, y, -math.pi / 2, reach, backs_off=True)  # into it


def test_a_strikes_plan_onto_the_line_keeps_the_strikes_plan_method() -> None:
    """``PlanTo.strike`` with a ``method``: the pilot's plan to the run-in point is of that
    shape (``RunIn``'s ``PLAN`` phase), not the config's."""
    for method in (None, "fast"):
        pilot = Pilot("home1", CONFIG, PilotStats(), FIELD)
        scene = RobotScene([[-0.4, 0.1, 0.0]], [[0.0, 0.0, 0.0]], 0.05)
        pilot.set_command(PlanTo(0.0, 0.0, 0.0, 0.8, strike=True, method=method))
        pilot.drive(0.0, [-0.4, 0.1, 0.0], [0.0, 0.0, 0.0], scene, 0)
        assert pilot.strike.run_in.phase is Phase.PLAN
        plan = pilot.plan
        assert plan is not None
        plan = plan.plan if isinstance(plan, AvoidedPlan) else plan
        assert plan.method == (method or CONFIG.planner.method)
        assert plan.samples.points[-1] == pytest.approx((-RUN_IN_M, 0.0))
