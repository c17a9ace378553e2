"""What a served frame shows: FIRASim's exact frame by default (every robot and the ball in
every frame, headings wrapped, the ball's z its radius), the camera model one option away; and
the served match drawn in the wire colours."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import pytest
from harness import FIRASIM, play, scenario
from wire import Client

from mirosot_sim.match.trace import TraceWriter
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.run import in_wire_colours
from mirosot_sim.net.server import ServeOptions
from mirosot_sim.net.session import MatchSession
from mirosot_sim.render.recorder import colour_names

BALL_RADIUS_M = 0.0427 / 2.0


def _spin(client: Client, env: Any, k: int) -> None:
    # blue 0 spins on the spot at about 13 rad/s: its heading passes pi twice a second
    client.send_wheels(False, {0: (-20.0, 20.0), 1: (0.0, 0.0), 2: (0.0, 0.0)})


def test_exact_frames_have_everything_every_frame_with_wrapped_headings(tmp_path: Path) -> None:
    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.0)
    trace = tmp_path / "trace.csv"
    played = play(
        scenario(FIRASIM), options, _spin, duration_s=1.5, observers=(TraceWriter(trace),)
    )
    frames = played.frames
    assert len(frames) == 91
    assert all(len(f.frame.robots_blue) == 3 and len(f.frame.robots_yellow) == 3 for f in frames)
    assert all(f.frame.HasField("ball") and f.frame.ball.z == BALL_RADIUS_M for f in frames)
    headings = [r.orientation for f in frames for r in f.frame.robots_blue if r.robot_id == 0]
    assert all(-math.pi < h <= math.pi for h in headings)
    turned = sum(abs(math.remainder(b - a, 2 * math.pi)) for a, b in itertools.pairwise(headings))
    assert turned > 3 * math.pi  # it did spin past pi: the wrap was needed
    rows = [line.split(",") for line in trace.read_text().splitlines()[1:]]
    assert all(-math.pi < float(r[4]) <= math.pi + 1e-6 for r in rows)


def test_the_camera_model_is_one_option_away() -> None:
    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.0, vision_model="camera")
    dropouts = Path(__file__).parent / "data" / "dropouts.yaml"
    played = play(scenario(FIRASIM, dropouts), options, _spin, duration_s=1.0)
    counts = [len(f.frame.robots_blue) + len(f.frame.robots_yellow) for f in played.frames]
    assert min(counts) < 6  # robots dropped
    assert any(not f.frame.HasField("ball") for f in played.frames)
    spinning = [r for f in played.frames[30:] for r in f.frame.robots_blue if r.robot_id == 0]
    assert spinning and all(-math.pi < r.orientation <= math.pi for r in spinning)
    assert max(abs(r.vorientation) for r in spinning) > 5.0  # the estimate's turn rate
    assert played.outcome.network["rounds"] == 60  # dropped robots need no command


@pytest.mark.parametrize("home", ["blue", "yellow"])
def test_a_served_match_is_drawn_in_the_wire_colours(home: str) -> None:
    colours = Colours(home)
    session = MatchSession(in_wire_colours(scenario(), colours), external=("home",))
    away = "yellow" if home == "blue" else "blue"
    assert colour_names(session.match) == {"home": home, "away": away}


def test_the_vision_model_options() -> None:
    from mirosot_sim.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(["serve", "s.yaml"]).vision_model == "exact"
    assert parser.parse_args(["serve", "s.yaml", "--vision-model", "camera"]).vision_model == (
        "camera"
    )
    assert parser.parse_args(["serve", "s.yaml", "--truth"]).vision_model == "exact"
    assert parser.parse_args(["serve", "s.yaml"]).transition_s is None  # the config's
    with pytest.raises(SystemExit) as exit_info:
        parser.parse_args(["serve", "s.yaml", "--vision-model", "noisy"])
    assert exit_info.value.code == 2
