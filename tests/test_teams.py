"""Teams and robot ids: string-like for files and JSON, and importable without pymunk."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

from mirosot_sim.teams import AWAY, BALL_ID, HOME, TEAMS, Team, other_team, robot_ids, team_of

ROBOT_IDS = robot_ids(3)

ROOT = Path(__file__).resolve().parents[1]


def test_teams_compare_and_serialise_as_their_words() -> None:
    assert TEAMS == (HOME, AWAY) == ("home", "away")
    assert {"home": 1}[HOME] == 1 and {HOME: 1}["home"] == 1
    assert json.dumps({HOME: [AWAY]}) == '{"home": ["away"]}'
    assert f"{HOME}1" == "home1" and str(AWAY) == "away"
    assert Team(yaml.safe_load("team: away")["team"]) is AWAY
    assert HOME.other is AWAY and AWAY.other is HOME
    assert other_team("home") is AWAY and other_team(AWAY) is HOME


def test_robot_ids_in_snapshot_order() -> None:
    assert ROBOT_IDS == ("home1", "home2", "home3", "away1", "away2", "away3")
    assert [team_of(r) for r in ROBOT_IDS] == [HOME] * 3 + [AWAY] * 3
    assert BALL_ID == "ball" and BALL_ID not in ROBOT_IDS


def test_vision_and_scenarios_load_no_pymunk() -> None:
    """Only the physics world imports pymunk: reading snapshots, estimating and loading a
    scenario file do not."""
    code = (
        "import sys, mirosot_sim.teams, mirosot_sim.vision, mirosot_sim.match.scenario\n"
        "import mirosot_sim.match.referee, mirosot_sim.match.expectations\n"
        "assert 'pymunk' not in sys.modules, 'imports'\n"
        "from mirosot_sim.match.scenario import load_scenario\n"
        f"load_scenario({str(ROOT / 'scenarios' / 'pass_and_shoot.yaml')!r})\n"
        "assert 'pymunk' not in sys.modules, 'load_scenario'\n"
        "from mirosot_sim.physics import World\n"
        "assert 'pymunk' in sys.modules  # the world is imported on first use\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=ROOT,
        env={"PYTHONPATH": str(ROOT), "PATH": ""},
        check=False,
    )
    assert done.returncode == 0, done.stderr
