"""Recordings (``run --replay``): what is kept, read back from JSON and from the replay page, a
full match's figures; the captions of restarts; the cards the video holds."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.errors import InputError
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import load_scenario
from mirosot_sim.render.captions import banner, caption
from mirosot_sim.render.recording import ANGLE_UNIT_RAD, QUANTUM_M, Capture, load

ROOT = Path(__file__).resolve().parents[2]
KICKOFF = ROOT / "scenarios" / "kickoff_3v3.yaml"

#: A goal within the first second: the ball kicked into the away goal from close by.
GOAL_SCENARIO = """\
name: quick_goal
duration_s: 1.5
config:
  vision: {enabled: false}
teams: {home: idle, away: idle}
placement:
  home1: {x: -0.6, y: 0.3, heading_deg: 0}
  away1: {x: 0.3, y: 0.5, heading_deg: 180}
  ball: {x: 0.55, y: 0.0}
script:
  - {t: 0.1, ball: true, command: kick, vx: 1.5, vy: 0.0}
"""


def goal_scenario(tmp_path: Path) -> Any:
    path = tmp_path / "quick_goal.yaml"
    path.write_text(GOAL_SCENARIO, encoding="utf-8")
    return load_scenario(path)


def played(scenario: Any, **kwargs: Any) -> tuple[Match, Capture]:
    capture = Capture()
    match = Match(scenario, observers=[capture], **kwargs)
    match.run()
    return match, capture


class Poses:
    """Every tick's truth, kept by an observer beside the capture."""

    def __init__(self) -> None:
        self.poses: list[np.ndarray] = []
        self.balls: list[np.ndarray] = []

    def on_start(self, match: Any) -> None:
        self.on_tick(match, match.snapshot)

    def on_tick(self, match: Any, snap: Any) -> None:
        self.poses.append(snap.robot_pose.copy())
        self.balls.append(np.array(snap.ball_position))

    def on_end(self, match: Any, result: Any) -> None:
        pass


def test_a_recording_keeps_every_tick_within_its_quantum(tmp_path: Path) -> None:
    truth, capture = Poses(), Capture()
    match = Match(load_scenario(KICKOFF), duration_s=2.0, observers=[truth, capture])
    match.run()
    back = load(capture.recording().save(tmp_path / "m.json"))
    assert back.ticks == len(truth.poses) == 121
    poses = np.stack(truth.poses)
    assert np.abs(back.poses[:, :, :2] - poses[:, :, :2]).max() <= QUANTUM_M / 2 + 1e-12
    turn = np.angle(np.exp(1j * (back.poses[:, :, 2] - poses[:, :, 2])))
    assert np.abs(turn).max() <= ANGLE_UNIT_RAD / 2 + 1e-9
    assert np.abs(back.ball - np.stack(truth.balls)).max() <= QUANTUM_M / 2 + 1e-12
    assert back.snapshot(60).t_s == pytest.approx(1.0)
    assert back.tick_at(1.0) == 60
    # the plans being followed, at the ticks they were followed
    k = next(i for i in range(back.ticks) if back.overlays(i))
    assert all(len(o.path) >= 2 for o in back.overlays(k))
    for i in range(back.ticks):  # the per-robot index finds what a plain scan of the spans does
        plain = sorted(
            (back.robot_ids[back.paths[p][0]], p) for p, a, b in back.spans if a <= i < b
        )
        found = sorted(
            (o.robot_id, next(p for p, _, _ in back.spans if back.paths[p][1] is o.path))
            for o in back.overlays(i)
        )
        assert found == plain
    assert [e["kind"] for e in back.events] == [e.kind.value for e in match.events]
    assert back.events[0]["text"] == "kick-off HOME: start of the match"


def test_the_replay_page_carries_the_recording(tmp_path: Path) -> None:
    _, capture = played(goal_scenario(tmp_path))
    rec = capture.recording()
    page = rec.save(tmp_path / "r.html")
    text = page.read_text(encoding="utf-8")
    assert "<script" in text and "http://" not in text and "https://" not in text
    back = load(page)
    assert back.to_dict() == json.loads(rec.to_json())
    goal = next(e for e in back.events if e["kind"] == "goal")
    assert goal["team"] == "home" and goal["tick"] == round(goal["t"] * back.rate_hz)
    assert back.hud(back.ticks - 1, 4.0).score == {"home": 1, "away": 0}
    assert back.hud(goal["tick"] - 1, 4.0).score == {"home": 0, "away": 0}


def test_what_is_no_recording_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}', encoding="utf-8")
    with pytest.raises(InputError, match="not a mirosot-sim-recording"):
        load(bad)
    bad.write_text('{"format": "mirosot-sim-recording", "version": 99}', encoding="utf-8")
    with pytest.raises(InputError, match="version 99"):
        load(bad)
    page = tmp_path / "page.html"
    page.write_text("<html><body>no data</body></html>", encoding="utf-8")
    with pytest.raises(InputError, match="no recording"):
        load(page)


def test_restarts_in_words() -> None:
    events = [
        Event(0.0, EventKind.KICKOFF, "home", {"half": 1}),
        Event(9.0, EventKind.GOAL, "away"),
        Event(9.0, EventKind.KICKOFF, "home", {"half": 1}),
        Event(12.0, EventKind.PENALTY, "away", {"reason": "defenders_in_goal_area"}),
        Event(20.0, EventKind.GOAL_KICK, "home", {"reason": "attackers_in_goal_area"}),
        Event(300.0, EventKind.HALF_TIME),
        Event(300.0, EventKind.KICKOFF, "away", {"half": 2}),
    ]
    words = [caption(events, i) for i in range(len(events))]
    assert words == [
        "kick-off HOME: start of the match",
        "GOAL AWAY",
        "kick-off HOME: after a goal",
        "penalty to AWAY: two or more home defenders in the goal area",
        "goal kick HOME: two or more away attackers in the home goal area",
        "half time: the teams change ends",
        "kick-off AWAY: second half",
    ]
    colours = {"home": "red", "away": "blue"}
    assert banner(events[1], {"home": 0, "away": 1}, colours) == (
        "GOAL",
        "AWAY (blue) scores: HOME 0 - 1 AWAY",
    )
    assert banner(events[3], {}, colours) is None


def test_the_video_holds_the_goal_card_for_2_s(tmp_path: Path) -> None:
    pytest.importorskip("pygame")
    from mirosot_sim.render.recorder import Recorder
    from mirosot_sim.render.renderer import to_rgb

    frames = tmp_path / "frames"
    recorder = Recorder(frames=frames, fps=30)
    match = Match(goal_scenario(tmp_path), observers=[recorder])
    match.run()
    goal = next(e for e in match.events if e.kind == EventKind.GOAL)
    assert recorder.held_frames == 60  # 2 s at 30 fps, once
    files = sorted(frames.iterdir())
    assert len(files) == math.floor(1.5 * 30) + 1 + 60
    pg = recorder.renderer.pg  # type: ignore[union-attr]
    # the frames due up to the tick before the goal's, then the card
    first_card = math.floor((goal.t_s - 1 / 60) * 30 + 1e-6) + 1
    rect = recorder.renderer.banner_rect  # type: ignore[union-attr]
    card = to_rgb(pg.image.load(str(files[first_card])))
    after = to_rgb(pg.image.load(str(files[first_card + 60])))
    before = to_rgb(pg.image.load(str(files[first_card - 1])))
    inside = (slice(rect.top + 2, rect.bottom - 2), slice(rect.left + 2, rect.right - 2))
    assert card[inside].mean() < 0.75 * before[inside].mean()  # the dark card
    assert np.array_equal(card, to_rgb(pg.image.load(str(files[first_card + 59]))))  # held
    assert not np.array_equal(card[inside], after[inside])  # and play goes on


def test_a_recording_renders_to_a_video_without_the_match(tmp_path: Path) -> None:
    pytest.importorskip("pygame")
    av = pytest.importorskip("av")
    from mirosot_sim.cli import main

    page = tmp_path / "goal.html"
    scenario = tmp_path / "goal.yaml"
    scenario.write_text(GOAL_SCENARIO, encoding="utf-8")
    assert main(["run", str(scenario), "--replay", str(page), "--json"]) in (0, 1)
    video = tmp_path / "again.mp4"
    assert main(["replay", str(page), "--video", str(video), "--fps", "30"]) == 0
    with av.open(str(video)) as c:
        frames = sum(1 for _ in c.decode(video=0))
    assert frames == math.floor(1.5 * 30) + 1 + 60  # as the match's own video: the card held
    assert main(["replay", str(tmp_path / "goal.yaml")]) == 2  # not a recording: one line


def test_placements_made_by_hand_replay_as_script_lines(tmp_path: Path) -> None:
    from mirosot_sim.render.sources import LiveSource

    scenario = load_scenario(KICKOFF)
    source = LiveSource(lambda seed: Match(scenario, seed=seed, duration_s=1.5))
    for _ in range(30):
        source.step()
    lines = [
        source.place("ball", 0.2, -0.1, 0.0),
        source.place("home2", -0.3, 0.2, math.radians(30.0)),
    ]
    assert all(line is not None for line in lines)
    kinds = [e.kind for e in source.match.events]
    assert kinds.count(EventKind.REPLACEMENT) == 2
    while not source.done:
        source.step()
    by_hand = source.match.result()
    text = (
        KICKOFF.read_text(encoding="utf-8") + "script:\n" + "\n".join(str(line) for line in lines)
    )
    replayed_path = tmp_path / "again.yaml"
    replayed_path.write_text(text, encoding="utf-8")
    again = Match(load_scenario(replayed_path), duration_s=1.5).run()
    assert again.digest == by_hand.digest
    untouched = Match(scenario, duration_s=1.5).run()
    assert untouched.digest != by_hand.digest


def test_the_robot_panel_says_command_plan_and_where_the_command_comes_from() -> None:
    from mirosot_sim.render.sources import LiveSource

    source = LiveSource(lambda seed: Match(load_scenario(KICKOFF), seed=seed, duration_s=1.0))
    for _ in range(20):
        source.step()
    lines, _profile = source.robot_info("home2")
    assert lines[0].startswith("home2")
    assert any(line.startswith("command: ") for line in lines)
    assert not any("script" in line for line in lines)  # the default team's own command
    assert source.match.scripted == frozenset()


def test_a_robot_placed_outside_the_walls_is_a_scenario_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        KICKOFF.read_text(encoding="utf-8")
        + "script:\n  - {t: 1, robot: home1, command: place, x: 0.9, y: 0.0}\n",
        encoding="utf-8",
    )
    with pytest.raises(InputError, match="outside the walls"):
        load_scenario(path)


def test_half_time_and_full_time_cards_are_held_too(tmp_path: Path) -> None:
    pytest.importorskip("pygame")
    from mirosot_sim.render.recorder import Recorder

    path = tmp_path / "halves.yaml"
    path.write_text(
        "name: halves\nfull_match: true\nconfig:\n  rules: {half_duration_s: 0.5}\n"
        "teams: {home: idle, away: idle}\n",
        encoding="utf-8",
    )
    recorder = Recorder(frames=tmp_path / "f", fps=10)
    match = Match(load_scenario(path), observers=[recorder])
    match.run()
    kinds = [e.kind.value for e in match.events]
    assert "half_time" in kinds and "full_time" in kinds
    assert recorder.held_frames == 2 * 20  # two cards of 2 s at 10 fps
    assert recorder.frames_written == math.floor(match.world.time_s * 10 + 1e-6) + 1 + 40


def test_text_and_lines_grow_with_the_frame() -> None:
    pytest.importorskip("pygame")
    from mirosot_sim.config import default_config
    from mirosot_sim.render import style
    from mirosot_sim.render.options import RenderOptions
    from mirosot_sim.render.renderer import Renderer

    config = default_config()
    small = Renderer.from_config(config, RenderOptions())
    big = Renderer.from_config(config, RenderOptions(size=(1920, 1080)))
    assert small.ui_scale == 1.0 and small.view.hud_px == style.HUD_PX
    assert big.ui_scale == 1.75
    assert big.view.hud_px >= 1.7 * style.HUD_PX
    assert big.widths["LINE_PX"] > small.widths["LINE_PX"]
    assert big.label_radius_px() > 1.5 * small.label_radius_px()
