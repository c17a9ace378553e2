"""Every built-in team asks for speeds its match's robot can give (strategy/speeds.py): each
team against each other on every shipped config plays 60 s without a bad command (the full
cross product is slow; a representative few run by default)."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from mirosot_sim.config import default_config, load_config
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.strategy.commands import CommandLimits
from mirosot_sim.strategy.speeds import REFERENCE_TOP_SPEED_MPS, TeamSpeeds, top_speed

ROOT = Path(__file__).resolve().parents[1]
FIRASIM = ROOT / "configs" / "firasim-vss.yaml"
VSSREFEREE = ROOT / "configs" / "vssreferee.yaml"
#: every shipped config: the default, the FIRASim-like robot, VSSReferee's rules (alone and with
#: the FIRASim robot, as a league team would use them)
CONFIGS: dict[str, tuple[Path, ...]] = {
    "default": (),
    "firasim-vss": (FIRASIM,),
    "vssreferee": (VSSREFEREE,),
    "firasim-vss+vssreferee": (FIRASIM, VSSREFEREE),
}
TEAMS = ("default", "strikers", "keeper_and_strikers", "scripted_hit")
REPRESENTATIVE = [
    ("default", "strikers", "firasim-vss"),
    ("keeper_and_strikers", "default", "firasim-vss+vssreferee"),
    ("scripted_hit", "default", "firasim-vss"),
]
SLOW = [
    pytest.param(*case, marks=pytest.mark.slow)
    for case in itertools.product(TEAMS, TEAMS, CONFIGS)
    if case not in REPRESENTATIVE
]


def _team(name: str, team: str) -> tuple[str, list[str]]:
    """The team's YAML entry and script lines: ``scripted_hit`` is the ``scripted`` team whose
    every robot strikes at the opponents' goal from the start (a hit without speed_mps)."""
    if name != "scripted_hit":
        return f"{{strategy: {name}}}", []
    goal_x = 0.75 if team == "home" else -0.75  # the goal it attacks in the first half
    lines = [
        f"  - {{t: 0.0, robot: {team}{k}, command: hit, target: [{goal_x}, 0.0]}}"
        for k in (1, 2, 3)
    ]
    return "{strategy: scripted}", lines


def _scenario(tmp_path: Path, home: str, away: str) -> Path:
    home_spec, home_script = _team(home, "home")
    away_spec, away_script = _team(away, "away")
    script = home_script + away_script
    text = "\n".join(
        [
            "name: speeds",
            "seed: 1",
            "duration_s: 60.0",
            "teams:",
            f"  home: {home_spec}",
            f"  away: {away_spec}",
            *(["script:", *script] if script else []),
        ]
    )
    path = tmp_path / "speeds.yaml"
    path.write_text(text + "\n", encoding="utf-8")
    return path


def test_the_default_robot_scales_by_exactly_one() -> None:
    config = default_config()
    assert top_speed(config) == REFERENCE_TOP_SPEED_MPS == 2.5
    speeds = TeamSpeeds.of(config)
    assert speeds.scale == 1.0
    for v in (1.6, 1.2, 0.25, 1.37 * 1.1, 0.1 + 0.2):  # the same bits, not merely close
        assert speeds.drive(v) == v and speeds.ball(v) == v
    left, right = 1.6 - 0.3, 1.6 + 0.3
    wheels = speeds.wheels(left, right)
    assert (wheels.left_mps, wheels.right_mps) == (left, right)


def test_the_firasim_robot_scales_to_its_motor() -> None:
    config = load_config(FIRASIM)
    top = config.motor.no_load_speed_rad_s * config.robot.wheel_radius_m  # 1.1986 < 1.2
    speeds = TeamSpeeds.of(config)
    assert speeds.scale == pytest.approx(top / 2.5)
    assert speeds.drive(1.6) == pytest.approx(1.6 * top / 2.5) and speeds.drive(1.6) < 1.2
    assert speeds.drive(3.0) == CommandLimits.of(config).wheel_mps == 1.2  # never above it
    wheels = speeds.wheels(-2.0, 2.0)
    assert (wheels.left_mps, wheels.right_mps) == (-1.2, 1.2)


@pytest.mark.parametrize(("home", "away", "config"), [*REPRESENTATIVE, *SLOW])
def test_built_in_teams_play_60_s_within_the_robot(
    tmp_path: Path, home: str, away: str, config: str
) -> None:
    scenario = load_scenario(_scenario(tmp_path, home, away), config_overrides=CONFIGS[config])
    result = Match(scenario, duration_s=60.0).run()
    assert result.error is None, result.error
    assert result.sim_time_s == pytest.approx(60.0)
