"""A video that explains itself: decoded frames show each team's colour where the HUD names it
and at the goal it defends, the ends swap at half time, the trail never jumps, the id label is
clear of the heading mark, the edges are anti-aliased, and the MP4 can be seeked every 2 s."""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import av
import numpy as np
import pytest

from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.render import style
from mirosot_sim.render.options import RenderOptions, parse_size
from mirosot_sim.render.recorder import Recorder
from mirosot_sim.render.renderer import Hud, Renderer, to_rgb
from mirosot_sim.render.sinks import Mp4Sink
from mirosot_sim.render.view import FieldView

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
TOLERANCE = 40  # H.264, crf 23, 4:2:0 chroma


def decoded(path: Path) -> list[np.ndarray]:
    with av.open(str(path)) as c:
        return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]


def near(rgb: np.ndarray, colour: tuple[int, ...], tol: int = TOLERANCE) -> np.ndarray:
    return np.all(np.abs(rgb.astype(int) - np.array(colour)) <= tol, axis=-1)


def tint(team: str) -> tuple[int, ...]:
    return tuple(int(c * style.GOAL_TINT) for c in style.TEAM[team])


def pocket_colour(frame: np.ndarray, view: FieldView, renderer: Renderer, side: int) -> Any:
    f = renderer.field
    x = side * (f.half_length + f.config.goal_depth_m / 2)
    u, v = view.pixel(x, 0.1)
    return frame[v - 2 : v + 3, u - 2 : u + 3].reshape(-1, 3).mean(axis=0)


@pytest.fixture(scope="module")
def two_halves(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Two 1-second halves of the default 3v3 match, recorded; the recorder's trail checked at
    every tick."""
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    folder = tmp_path_factory.mktemp("halves")
    override = folder / "short_halves.yaml"
    override.write_text("rules:\n  half_duration_s: 1.0\n")
    scenario = load_scenario(SCENARIOS / "kickoff_3v3.yaml", config_overrides=(override,))
    path = folder / "halves.mp4"
    recorder = Recorder(video=path, fps=30)
    longest: list[float] = []

    class TrailWatch:
        def on_start(self, match: Any) -> None: ...

        def on_tick(self, match: Any, snapshot: Any) -> None:
            for piece in recorder.trail_pieces():
                longest.append(float(np.max(np.hypot(*np.diff(piece, axis=0).T))))

        def on_end(self, match: Any, result: Any) -> None: ...

    match = Match(scenario, duration_s=1.9, observers=[recorder, TrailWatch()])
    result = match.run()
    assert result.error is None
    kinds = [e["kind"] for e in result.events]
    assert "half_time" in kinds
    return {
        "frames": decoded(path),
        "renderer": recorder.renderer,
        "longest": longest,
        "config": match.config,
        "path": path,
    }


def test_the_hud_names_each_team_in_its_colour(two_halves: dict[str, Any]) -> None:
    renderer: Renderer = two_halves["renderer"]
    frame = two_halves["frames"][10]
    for team in ("home", "away"):
        span = renderer.hud_spans[team]
        box = frame[span.top : span.bottom, span.left : span.right]
        coloured = near(box, style.TEAM[team], 60).sum()
        other = near(box, style.TEAM["away" if team == "home" else "home"], 60).sum()
        assert coloured > 30 and other == 0, (team, coloured, other)
    # HOME (red) on the left of the strip, AWAY (blue) right of it
    assert renderer.hud_spans["home"].right <= renderer.hud_spans["away"].left


def test_the_goals_carry_their_defenders_colour_and_swap_at_half_time(
    two_halves: dict[str, Any],
) -> None:
    renderer: Renderer = two_halves["renderer"]
    frames = two_halves["frames"]
    view = renderer.view
    first, second = frames[15], frames[45]  # 0.5 s and 1.5 s at 30 fps
    # first half: home defends the goal at -x
    assert np.allclose(pocket_colour(first, view, renderer, -1), tint("home"), atol=TOLERANCE)
    assert np.allclose(pocket_colour(first, view, renderer, 1), tint("away"), atol=TOLERANCE)
    # second half: the ends changed
    assert np.allclose(pocket_colour(second, view, renderer, -1), tint("away"), atol=TOLERANCE)
    assert np.allclose(pocket_colour(second, view, renderer, 1), tint("home"), atol=TOLERANCE)


def test_the_trail_has_no_segment_longer_than_a_robot_moves_in_a_frame(
    two_halves: dict[str, Any],
) -> None:
    # half time puts the ball back on the centre spot: the trail breaks there
    limit = two_halves["config"].planner.vmax_mps / 30  # the robots' top speed, 30 fps
    assert two_halves["longest"], "no trail was drawn"
    assert max(two_halves["longest"]) <= limit


def test_a_goal_breaks_the_trail(fake_match: Any, player: Callable[..., None]) -> None:
    """The ball goes in at 0.5 s and is placed on the centre spot: two pieces, no jump."""

    def ball(t: float) -> tuple[float, float]:
        return (0.6 + 0.4 * t, 0.0) if t < 0.5 else (0.0, 0.0)

    rec = Recorder(fps=30, options=RenderOptions(trail_s=1.0))

    def add_goal_at_half_a_second(t: float) -> tuple[float, float]:
        if t >= 0.5 and not fake_match.events:
            fake_match.events.append(Event(0.5, EventKind.GOAL, "home"))
        return ball(t)

    player(rec, fake_match, add_goal_at_half_a_second, 0.8, end=False)
    pieces = rec.trail_pieces()
    assert len(pieces) == 2
    assert all(np.max(np.hypot(*np.diff(p, axis=0).T)) < 0.01 for p in pieces)
    assert tuple(pieces[1][0]) == (0.0, 0.0)
    rec.close()


def test_the_restart_and_its_reason_show_for_a_few_seconds(
    fake_match: Any, player: Callable[..., None], tmp_path: Path
) -> None:
    from render_support import make_snapshot

    from mirosot_sim.render.recorder import NOTE_S, hud_of

    fake_match.events = [
        Event(1.0, EventKind.PENALTY, "away", {"reason": "defenders_in_goal_area", "side": -1})
    ]
    note = hud_of(fake_match, make_snapshot(t=1.5)).note
    assert note == "penalty to AWAY: two or more home defenders in the goal area"
    assert hud_of(fake_match, make_snapshot(t=1.0 + NOTE_S + 0.1)).note is None
    assert 2.0 <= NOTE_S <= 6.0


def test_the_id_label_sits_on_the_team_colour_in_every_heading(config: Any) -> None:
    """Without the ids, the square the label covers is team colour only, whatever the heading:
    neither the heading mark nor the stripe reaches under the label."""
    from render_support import make_snapshot

    for ppm in (300.0, 447.0, 900.0):
        r_ids = Renderer.from_config(config, RenderOptions(px_per_m=ppm))
        plain = Renderer.from_config(
            config, RenderOptions(px_per_m=ppm, overlays=frozenset({"hud"}))
        )
        plain._heading_from_m = r_ids._heading_from_m  # the same picture but for the labels
        for heading in np.linspace(-math.pi, math.pi, 24, endpoint=False):
            snap = make_snapshot(robots={"home1": (-0.48, 0.05, float(heading))})
            img = to_rgb(plain.draw(snap))
            label = r_ids._label("home", "1")
            u, v = (int(c) for c in r_ids._px((-0.48, 0.05))[0])
            rect = label.get_rect(center=(u, v))
            box = img[rect.top : rect.bottom, rect.left : rect.right]
            assert near(box, style.TEAM["home"], 0).all(), (ppm, heading)


def test_robot_edges_are_anti_aliased(config: Any) -> None:
    from render_support import make_snapshot

    r = Renderer.from_config(config, RenderOptions(px_per_m=400.0, overlays=frozenset()))
    img = to_rgb(r.draw(make_snapshot(robots={"home1": (-0.48, 0.05, 0.3)})))
    u, v = (int(c) for c in r.view.to_px((-0.48, 0.05)))
    box = img[v - 25 : v + 25, u - 25 : u + 25].reshape(-1, 3).astype(int)
    red, field = np.array(style.TEAM["home"]), np.array(style.FIELD)
    # pixels strictly between the team colour and the field: the blended edge
    t = ((box - field) @ (red - field)) / ((red - field) @ (red - field))
    on_line = np.linalg.norm(box - (field + np.outer(t, red - field)), axis=1) < 12
    blended = on_line & (t > 0.15) & (t < 0.85)
    assert blended.sum() >= 20


def test_size_and_scale(config: Any) -> None:
    assert parse_size("1280x720") == (1280, 720)
    r = Renderer.from_config(config, RenderOptions(size=(1280, 720)))
    assert r.size == (1280, 720)
    # the field fits between the strips, centred
    assert r.view.px_per_m == pytest.approx((720 - style.HUD_PX - style.LEGEND_PX) / 1.39, rel=0.02)
    hi = Renderer.from_config(config, RenderOptions(px_per_m=900.0))
    assert hi.size[0] == 2 * math.ceil(0.5 * 1.79 * 900.0)


def test_keyframes_at_most_every_2_s_and_crf(tmp_path: Path, config: Any) -> None:
    from render_support import make_snapshot

    r = Renderer.from_config(config, RenderOptions(px_per_m=200.0))
    sizes = {}
    for crf in (18, 35):
        path = tmp_path / f"k{crf}.mp4"
        with Mp4Sink(path, 30, r.size, crf=crf) as sink:
            for k in range(200):  # 6.7 s
                sink.write(r.draw(make_snapshot(t=k / 30, ball=(0.3 * math.cos(k / 9), 0.1))), k)
        with av.open(str(path)) as c:
            base = c.streams.video[0].time_base
            keys = sorted(
                float(p.pts * base) for p in c.demux(video=0) if p.is_keyframe and p.pts is not None
            )
        assert keys[0] == 0.0 and len(keys) >= 4
        assert max(np.diff(keys)) <= 2.0 + 1e-9  # seconds between keyframes
        sizes[crf] = path.stat().st_size
    assert sizes[18] > sizes[35]  # lower crf: better and bigger
    with pytest.raises(ValueError):
        Mp4Sink(tmp_path / "bad.mp4", 30, r.size, crf=60)


def test_the_legend_names_the_overlays_shown(config: Any) -> None:
    every = Renderer.from_config(config, RenderOptions(px_per_m=300.0))
    names = [n for n, _ in every.legend_entries()]
    assert names == [
        "home path",
        "away path",
        "polygon",
        "deviated polygon",
        "avoidance margin",
        "ball trail",
    ]
    only = Renderer.from_config(
        config, RenderOptions(px_per_m=300.0, overlays=frozenset({"trail", "hud"}))
    )
    assert [n for n, _ in only.legend_entries()] == ["ball trail"]
    strip = to_rgb(only.background)[-only.view.legend_px :]
    assert near(strip, style.TRAIL, 0).sum() >= style.LEGEND_SWATCH_PX  # the swatch is drawn
    bare = Renderer.from_config(config, RenderOptions(px_per_m=300.0, overlays=frozenset()))
    assert bare.view.legend_px == 0
    # the overlay colours are far apart from each other and from the ball
    colours = [c for _, c in every.legend_entries()] + [style.BALL]
    gaps = [math.dist(a, b) for i, a in enumerate(colours) for b in colours[i + 1 :]]
    assert min(gaps) > 60


def test_hud_clock_is_the_half_and_mm_ss() -> None:
    hud = Hud({"home": 3, "away": 1}, 425.0, half=2, half_t_s=125.4)
    assert hud.lines()[:2] == ("HOME (red) 3 - 1 AWAY (blue)", "2nd half 02:05")
