"""The match loop end to end: determinism, the paper's test problem in physics, mirroring,
shipped scenarios, the command line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from mirosot_sim.cli import main
from mirosot_sim.field import Field
from mirosot_sim.match.loop import Match
from mirosot_sim.match.pilot import Pilot, PilotStats, RobotScene
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.planning import Obstacle, Plan
from mirosot_sim.strategy.commands import FollowWaypoints, GoToPose, Hold, PlanTo, WheelSpeeds
from mirosot_sim.testing import assert_deterministic, config_with, mirrored, play, situation

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def test_same_seed_same_digest_other_seeds_differ() -> None:
    s = load_scenario(SCENARIOS / "defend.yaml")
    digest = assert_deterministic(s, seed=3)
    others = {play(s, seed=k, duration_s=2.0).digest for k in (4, 5)}
    assert digest not in others
    assert len(others) == 2


def test_noise_off_is_seed_independent() -> None:
    s = situation(
        {"home2": (-0.2, 0.0, 0.0), "away2": (0.3, 0.1, 180.0)},
        ball=(0.0, 0.0),
        config=config_with("vision: {enabled: false}"),
        duration_s=1.5,
    )
    assert play(s, seed=1).digest == play(s, seed=2).digest


def _follow_test_problem(config_overrides: str) -> dict[str, float]:
    """Play Section 7's problem in physics; measure arrival against the plan."""
    scenario = load_scenario(SCENARIOS / "paper_test_problem.yaml")
    if config_overrides:
        scenario = load_scenario(
            SCENARIOS / "paper_test_problem.yaml", config_overrides=(_write(config_overrides),)
        )
    match = Match(scenario)
    match.tick()
    pilot = match.pilots["home1"]
    plan = pilot.plan
    # the avoidance found nothing in the way: the robot follows the plan itself
    assert isinstance(plan, Plan) and plan.method == "min-time"
    target = plan.target
    best = (math.inf, 0.0, 0.0, 0.0)
    max_slip = 0.0
    for _ in range(int(2.4 * 60)):
        snap = match.tick()
        x, y, theta = snap.robot_pose[0]
        d = math.hypot(x - target.x, y - target.y)
        if d < best[0]:
            v = snap.robot_velocity[0]
            best = (d, theta, math.hypot(v[0], v[1]), snap.t_s)
        if snap.t_s <= plan.travel_time:  # along the plan, before the body meets the ball
            max_slip = max(max_slip, float(np.hypot(*snap.wheel_slip[0].T).max()))
    d, theta, speed, t = best
    return {
        "distance_m": d,
        "heading_error_rad": abs((theta - target.theta + math.pi) % (2 * math.pi) - math.pi),
        "speed_mps": speed,
        "planned_speed_mps": plan.v_end,
        "time_s": t,
        "planned_time_s": plan.travel_time,
        "max_slip_mps": max_slip,
        "plans": pilot.stats.plans,
    }


def _write(text: str) -> Path:
    import tempfile

    path = Path(tempfile.mkdtemp()) / "override.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_paper_test_problem_followed_in_physics() -> None:
    r = _follow_test_problem("")
    assert r["distance_m"] <= 0.02
    assert r["heading_error_rad"] <= math.radians(5.0)
    assert r["speed_mps"] == pytest.approx(r["planned_speed_mps"], rel=0.10)
    assert r["time_s"] == pytest.approx(r["planned_time_s"], rel=0.05)
    assert r["max_slip_mps"] < 0.05  # no wheel skid


def test_doubled_limits_make_the_wheels_skid() -> None:
    r = _follow_test_problem("planner: {at_max_mps2: 4.0, ar_max_mps2: 8.0}\n")
    assert r["max_slip_mps"] > 0.2


def test_mirrored_scenario_gives_mirrored_trace() -> None:
    s = situation(
        {"home1": (-0.70, 0.05, 90.0), "home2": (-0.3, -0.2, 30.0), "away2": (0.35, 0.25, 200.0)},
        ball=(0.1, 0.1),
        config=config_with("vision: {enabled: false}"),
        duration_s=1.0,
    )
    a, b = Match(s), Match(mirrored(s))
    swap = {"home1": "away1", "home2": "away2", "away2": "home2"}
    worst = 0.0
    for _ in range(60):
        sa, sb = a.tick(), b.tick()
        for rid, other in swap.items():
            pa = sa.robot_pose[sa.index(rid)]
            pb = sb.robot_pose[sb.index(other)]
            worst = max(worst, abs(pa[0] + pb[0]), abs(pa[1] + pb[1]))
        worst = max(worst, float(np.abs(sa.ball_position + sb.ball_position).max()))
    assert worst < 1e-6


def test_run_json_contract(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    code = main(
        [
            "run",
            str(SCENARIOS / "defend.yaml"),
            "--duration",
            "1",
            "--seed",
            "2",
            "--json",
            "--trace",
            str(trace),
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code in (0, 1)
    for key in (
        "scenario",
        "seed",
        "score",
        "sim_time_s",
        "wall_time_s",
        "real_time_factor",
        "events",
        "expectations",
        "metrics",
        "digest",
    ):
        assert key in out
    assert out["seed"] == 2
    assert out["sim_time_s"] == pytest.approx(1.0)
    assert {"planner_calls", "mean_plan_time_ms", "wheel_skid_time_s", "robot_collisions"} <= set(
        out["metrics"]
    )
    rows = trace.read_text().splitlines()
    assert rows[0] == "t,id,x,y,theta,vx,vy,omega"
    objects = 5  # home1..home3, away3 and the ball
    assert len(rows) - 1 == objects * 61  # t = 0 and 60 ticks


def test_run_bad_input_is_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("duration_s: 1\nteams: {home: nobody}\n")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "teams.home" in err[0] and ":2:" in err[0]
    with pytest.raises(SystemExit) as info:
        main(["run", str(bad), "--duration", "-3"])
    assert info.value.code == 2


BOOM = """
class Boom:
    def __init__(self, team, params, rng):
        pass

    def decide(self, view):
        raise RuntimeError("kaput")
"""


def test_strategy_error_names_team_and_strategy(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    (tmp_path / "boom_team.py").write_text(BOOM)
    monkeypatch.syspath_prepend(str(tmp_path))
    path = tmp_path / "boom.yaml"
    path.write_text(
        "duration_s: 1\nteams: {away: 'boom_team:Boom'}\n"
        "placement:\n  home1: {x: -0.7, y: 0}\n  away1: {x: 0.7, y: 0, heading_deg: 180}\n"
    )
    assert main(["run", str(path), "--json"]) == 1
    captured = capsys.readouterr()
    out = json.loads(captured.out)
    assert out["error"] == (
        "away strategy 'boom_team:Boom' raised at tick 0 (t = 0.000 s) in boom_team.py:7: "
        "RuntimeError: kaput"
    )
    assert "Traceback" not in captured.err
    assert out["sim_time_s"] == 0.0


class _Untouchable(RobotScene):
    """A scene that fails the test if a pilot reads it."""

    def others(self, index: int) -> list[Obstacle]:
        raise AssertionError("the obstacles were built on a tick that did not plan")


def test_the_pilot_returns_its_wheel_set_points() -> None:
    """``Pilot.drive`` owns its drive: raw wheels as given, a hold braking within traction
    from how the robot was last asked to move, the obstacles read only to plan."""
    cfg = config_with()
    pilot = Pilot("home1", cfg, PilotStats(), Field(cfg.field))
    scene = _Untouchable([[0.0, 0.0, 0.0]], [[0.5, 0.0, 0.0]], 0.05)
    pilot.set_command(WheelSpeeds(0.2, 0.4))
    assert pilot.drive(0.0, [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], scene, 0) == (0.2, 0.4)
    pilot.set_command(Hold())
    left, right = pilot.drive(1 / 60, [0.0, 0.0, 0.0], [0.3, 0.0, 3.0], scene, 0)
    # from v = 0.3 m/s, omega = 0.2 m/s / 0.066 m = 3.03 rad/s (what it was last asked for):
    # down by a_tMax dt = 2/60 m/s and by 0.6 (2 mu g / track) dt = 1.355 rad/s
    track, dt = cfg.robot.wheel_track_m, 1 / 60
    mu_g = cfg.robot.ground_friction * cfg.physics.gravity_mps2
    v = 0.3 - cfg.planner.at_max_mps2 * dt  # 0.2667 m/s
    omega = 0.2 / track - 0.6 * 2 * mu_g / track * dt  # 1.676 rad/s
    assert left == pytest.approx(v - omega * track / 2, abs=1e-12)  # 0.2114 m/s
    assert right == pytest.approx(v + omega * track / 2, abs=1e-12)  # 0.3220 m/s
    pilot.set_command(GoToPose(0.3, 0.0, 0.0))  # the pose controller needs no obstacles
    left, right = pilot.drive(2 / 60, [0.0, 0.0, 0.0], [v, 0.0, 0.0], scene, 0)
    # straight ahead: omega from 1.676 rad/s down by at most 60 rad/s^2 dt = 1 rad/s, and v up
    # by at most 2 m/s^2 dt
    assert 0.5 * (left + right) == pytest.approx(pilot.last_v)
    assert v < pilot.last_v <= v + cfg.planner.at_max_mps2 * dt + 1e-12
    assert pilot.last_omega == pytest.approx(omega - 1.0, abs=1e-12)


def test_a_new_order_keeps_the_plan_only_when_it_is_of_the_same_kind() -> None:
    """``Pilot.set_command``: another kind of order drops the plan, the same kind keeps it (the
    pilot re-plans when the target moves), and waypoints restart unless the order is equal."""
    cfg = config_with()
    pilot = Pilot("home1", cfg, PilotStats(), Field(cfg.field))
    plan = object()
    pilot.set_command(PlanTo(0.3, 0.0, 0.0, 1.0))
    pilot.plan = plan  # type: ignore[assignment]
    moved = PlanTo(0.35, 0.0, 0.0, 1.0)
    pilot.set_command(moved)
    assert pilot.command is moved and pilot.plan is plan
    pilot.set_command(GoToPose(0.3, 0.0))
    assert pilot.plan is None and isinstance(pilot.command, GoToPose)
    route = FollowWaypoints(((0.1, 0.0), (0.2, 0.0), (0.3, 0.0)))
    pilot.set_command(route)
    pilot.waypoint = 2
    pilot.set_command(FollowWaypoints(((0.1, 0.0), (0.2, 0.0), (0.3, 0.0))))  # equal: goes on
    assert pilot.waypoint == 2
    pilot.set_command(FollowWaypoints(((0.1, 0.0), (0.2, 0.1))))  # new waypoints: from the first
    assert pilot.waypoint == 0
