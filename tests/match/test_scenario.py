"""Scenario files: the shipped ones load, and bad ones give one-line errors with key and line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from mirosot_sim.cli import main
from mirosot_sim.errors import InputError
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.match.script import Plan

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path: Path) -> None:
    scenario = load_scenario(path)
    assert scenario.match_duration_s > 0
    assert set(scenario.teams) == {"home", "away"}


@pytest.mark.parametrize("path", sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenarios_print_json(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``run --json`` prints one JSON object for every shipped scenario: no numpy scalar
    (a numpy bool from an expectation once broke it) reaches the encoder."""
    code = main(["run", str(path), "--json", "--duration", "1.5"])
    out = json.loads(capsys.readouterr().out)
    assert code in (0, 1) and out["scenario"] == path.stem
    assert out["sim_time_s"] == pytest.approx(1.5)
    assert all(type(e["passed"]) is bool for e in out["expectations"])
    assert len(out["expectations"]) == len(load_scenario(path).expectations)


def test_paper_test_problem_values() -> None:
    s = load_scenario(SCENARIOS / "paper_test_problem.yaml")
    assert s.robot_ids == ("home1",)
    p = s.placement["home1"]
    assert math.degrees(p.theta) == pytest.approx(225.0)
    assert math.hypot(p.vx, p.vy) == pytest.approx(1.0)
    assert p.vx < 0 and p.vy < 0  # moving along 225 deg
    (cmd,) = s.script
    assert isinstance(cmd.action, Plan) and cmd.command == "plan"
    assert (cmd.action.x, cmd.action.y, cmd.action.speed_mps) == (0.10, -0.45, 1.0)
    assert cmd.action.heading_rad == pytest.approx(math.pi)
    assert s.config.vision.enabled is False
    assert s.duration_s == 2.5


def test_full_match_duration() -> None:
    s = load_scenario(SCENARIOS / "kickoff_3v3.yaml")
    assert s.duration_s is None
    assert s.match_duration_s == pytest.approx(600.0)
    assert s.robot_ids == ("home1", "home2", "home3", "away1", "away2", "away3")


BASE = "duration_s: 1\n"


@pytest.mark.parametrize(
    ("text", "line", "key", "fragment"),
    [
        ("duraton_s: 3\n", 2, "duraton_s", "did you mean 'duration_s'"),
        ("teams: {home: defualt}\n", 2, "teams.home", "did you mean 'default'"),
        ("placement:\n  home1: {x: 0.1}\n", 3, "placement.home1.y", "missing key 'y'"),
        ("placement:\n  home7: {x: 0, y: 0}\n", 3, "placement.home7", "beyond the team size"),
        ("placement:\n  homer: {x: 0, y: 0}\n", 3, "placement.homer", "unknown robot 'homer'"),
        (
            "script:\n  - {t: 1, robot: home1, command: fly}\n",
            3,
            "script[0].command",
            "unknown command 'fly' (valid: wheels, go_to",
        ),
        ("script:\n  - {t: -1, robot: home1, command: hold}\n", 3, "script[0].t", ">= 0"),
        (
            "script:\n  - {robot: home1, command: wheels, left_mps: 1}\n",
            3,
            "script[0].right_mps",
            "missing key",
        ),
        ("expect:\n  - goal: {team: red}\n", 3, "expect[0].goal.team", "one of home, away"),
        ("expect:\n  - score: {home: 1}\n", 3, "expect[0].score.away", "missing key"),
        ("config:\n  robot:\n    mass_kg: -1\n", 4, "robot.mass_kg", "must be > 0"),
        ("seed: -3\n", 2, "seed", "must be >= 0"),
        (
            "expect:\n  - gaol: home\n",
            3,
            "expect[0].gaol",
            "unknown expectation 'gaol' (did you mean 'goal'?)",
        ),
        (
            "expect:\n  - no_skid: {robot: home1, max_slip: 0.1}\n",
            3,
            "expect[0].no_skid.max_slip",
            "did you mean 'max_slip_mps'",
        ),
        (
            "expect:\n  - goal: home\n    score: {home: 1, away: 0}\n",
            4,
            "expect[0].score",
            "one expectation per entry",
        ),
        (
            "expect:\n  - min_clearance: {min_m: 0.1, robots: [home1, hom2]}\n",
            3,
            "expect[0]",
            "unknown robot 'hom2' (did you mean 'home2'?)",
        ),
        (
            "script:\n  - {robot: home1, command: wheel, left_mps: 1}\n",
            3,
            "script[0].command",
            "unknown command 'wheel' (did you mean 'wheels'?)",
        ),
        (
            "script:\n  - {robot: home1, command: hit, speed_mps: 1}\n",
            3,
            "script[0]",
            "a hit needs direction_deg or target",
        ),
        (
            "script:\n  - {robot: home1, command: waypoints, points: [[0, 0], [1]]}\n",
            3,
            "script[0].points[1]",
            "expected a list of 2",
        ),
        (
            "script:\n  - {robot: home1, command: go_to, x: 0, y: 0, speed_mps: -1}\n",
            3,
            "script[0].speed_mps",
            "must be >= 0",
        ),
        ("script:\n  - {robot: home1, ball: true, command: hold}\n", 3, "script[0]", "one of them"),
        (
            "script:\n  - {ball: true, command: kick, vx: 1, speed_mps: 1}\n",
            3,
            "script[0]",
            "not both",
        ),
        (
            "script:\n  - {ball: true, command: hold}\n",
            3,
            "script[0].command",
            "(valid: kick, place)",
        ),
        (
            "placement:\n  home1: {x: 0, y: 0, vx: 1, speed_mps: 1}\n",
            3,
            "placement.home1",
            "not both",
        ),
        (
            "placement:\n  ball: {x: 0, y: 0, heading_deg: 3}\n",
            3,
            "placement.ball.heading_deg",
            "unknown key",
        ),
        (
            "placement:\n  home1: {x: 0, y: 0}\nscript:\n  - {robot: away1, command: hold}\n",
            5,
            "script[0]",
            "not in this scenario",
        ),
        (
            "teams:\n  home: {strategy: idle, params: 3}\n",
            3,
            "teams.home.params",
            "mapping of strategy parameters",
        ),
        ("full_match: true\n", 2, "full_match", "not both"),
    ],
)
def test_bad_scenarios(tmp_path: Path, text: str, line: int, key: str, fragment: str) -> None:
    path = write(tmp_path, BASE + text)
    with pytest.raises(InputError) as info:
        load_scenario(path)
    err = info.value
    assert (err.source, err.key, err.line) == (str(path), key, line)
    assert fragment in err.message
    assert err.one_line() == f"{path}:{line}: {key}: {err.message}"  # file:line: key: message


def test_duration_required(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="duration_s"):
        load_scenario(write(tmp_path, "teams: {home: idle}\n"))


def test_validate_reports_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(SCENARIOS / "defend.yaml")]) == 0
    assert "ok (scenario)" in capsys.readouterr().out
    bad = write(tmp_path, BASE + "teams: {home: nobody}\n")
    assert main(["validate", str(bad)]) == 2
    out = capsys.readouterr().out.strip()
    assert out.startswith(f"mirosot-sim: error: {bad}:2: teams.home: unknown strategy")


def test_team_colours_are_the_renderers_and_reach_the_scenario(tmp_path: Path) -> None:
    from mirosot_sim.match.scenario import TEAM_COLOURS
    from mirosot_sim.render import style

    named = getattr(style, "COLOUR_NAMES", None)  # the renderer's table of team colours
    if named is not None:
        assert tuple(named) == TEAM_COLOURS
    assert TEAM_COLOURS[:2] == ("red", "blue")  # the paper's home and away
    scenario = load_scenario(write(tmp_path, BASE + "teams: {home: {colour: yellow}}\n"))
    assert (scenario.teams["home"].colour, scenario.teams["away"].colour) == ("yellow", "blue")


def test_a_placement_that_touches_is_no_overlap(tmp_path: Path) -> None:
    """Footprints side by side (7.5 cm apart, robots 7.5 cm) and a ball against a robot's front
    (centre 0.0375 + 0.02135 m away) are where a scenario may put them."""
    text = (
        "placement:\n  home1: {x: 0.0, y: 0.0}\n  home2: {x: 0.075, y: 0.0}\n"
        "  ball: {x: -0.05885, y: 0.0}\n"
    )
    scenario = load_scenario(write(tmp_path, BASE + text))
    assert set(scenario.placement) == {"home1", "home2", "ball"}
    nearer = text.replace("0.075", "0.07")
    with pytest.raises(InputError, match="home2's footprint overlaps home1's"):
        load_scenario(write(tmp_path, BASE + nearer))
