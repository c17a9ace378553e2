"""The recording observer: command-line options, the frame clock, what it reads from a match,
the progress bar, and the one-line errors (unknown overlay, missing render extra)."""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from mirosot_sim.errors import InputError
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.render import style
from mirosot_sim.render.options import OVERLAYS, RenderOptions, parse_overlays
from mirosot_sim.render.recorder import DEFAULT_FPS, Recorder, describe_event, hud_of
from mirosot_sim.render.recorder import recorder_from_args as from_args
from mirosot_sim.render.renderer import Renderer, to_rgb


def still(t: float) -> tuple[float, float]:
    return (0.1, 0.15)


def args(**kw: Any) -> argparse.Namespace:
    base = {"video": None, "frames": None, "fps": None, "overlay": None}
    return argparse.Namespace(**{**base, **kw})


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


# --- --overlay ------------------------------------------------------------------------------
def test_parse_overlays() -> None:
    assert parse_overlays(None) == frozenset(OVERLAYS) == parse_overlays("all")
    assert parse_overlays("paths, hud") == {"paths", "hud"}
    assert parse_overlays("none") == frozenset() == parse_overlays("")


def test_unknown_overlay_is_one_line() -> None:
    with pytest.raises(InputError) as err:
        parse_overlays("paths,bezier")
    line = err.value.one_line()
    assert line.startswith("<command line>: --overlay: unknown overlay 'bezier'")
    assert "paths, polygons, margins, trail, hud, ids" in line and "\n" not in line


# --- recorder_from_args -----------------------------------------------------------------------
def test_from_args_defaults(tmp_path: Path) -> None:
    rec = from_args(args(video=str(tmp_path / "m.mp4")), quiet=True)
    assert rec.fps == DEFAULT_FPS == 30
    assert rec.options.overlays == frozenset(OVERLAYS)
    assert rec.progress_stream is None and not rec.verbose
    rec = from_args(args(frames=str(tmp_path / "f"), fps=12, overlay="trail"), quiet=False)
    assert (rec.fps, rec.options.overlays, rec.video) == (12, {"trail"}, None)
    assert rec.progress_stream is sys.stderr and rec.verbose


def test_from_args_bad_paths(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"--video: directory .* does not exist"):
        from_args(args(video=str(tmp_path / "no" / "m.mp4")))
    with pytest.raises(InputError, match=r"--video: .* is a directory"):
        from_args(args(video=str(tmp_path)))
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match=r"--frames: .* not a directory"):
        from_args(args(frames=str(tmp_path / "file")))


@pytest.mark.parametrize("module", ["av", "pygame"])
def test_missing_extra_names_the_install_command(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, module: str
) -> None:
    monkeypatch.setitem(sys.modules, module, None)  # ``import module`` now fails
    with pytest.raises(InputError) as err:
        from_args(args(video=str(tmp_path / "m.mp4")))
    line = err.value.one_line()
    assert line == (
        f"<command line>: --video: recording needs the render extra ({module} missing): "
        "pip install 'mirosot-sim[render]'"
    )


# --- the frame clock ------------------------------------------------------------------------
@pytest.mark.parametrize(("fps", "frames"), [(60, 31), (30, 16), (7, 4), (120, 61)])
def test_every_due_frame_once(
    tmp_path: Path, fake_match: Any, player: Callable[..., None], fps: int, frames: int
) -> None:
    """0.5 s at 60 Hz camera ticks: floor(0.5 fps) + 1 frames; 120 fps repeats each snapshot."""
    rec = Recorder(frames=tmp_path, fps=fps, options=RenderOptions(px_per_m=100.0))
    player(rec, fake_match, still, 0.5)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert rec.frames_written == frames == len(names)
    assert names[0] == "frame_000000.png" and names[-1] == f"frame_{frames - 1:06d}.png"


def test_recorder_only_reads_the_match(
    tmp_path: Path, fake_match: Any, player: Callable[..., None]
) -> None:
    before = (fake_match.referee.score, list(fake_match.events), fake_match.duration_s)
    rec = Recorder(video=tmp_path / "m.mp4", frames=tmp_path / "png", fps=30)
    player(rec, fake_match, still, 0.5)
    assert (fake_match.referee.score, list(fake_match.events), fake_match.duration_s) == before
    assert fake_match.overlay_calls == 16  # once per frame drawn, not per camera tick
    assert len(list((tmp_path / "png").iterdir())) == 16 and (tmp_path / "m.mp4").is_file()


def test_overlays_from_the_match_are_drawn(
    tmp_path: Path, fake_match: Any, player: Callable[..., None]
) -> None:
    path = np.stack([np.linspace(-0.3, 0.3, 20), np.full(20, -0.2)], -1)
    fake_match.plans = [PathOverlay("away2", path, (path[::6],))]
    rec = Recorder(frames=tmp_path, fps=30, options=RenderOptions(px_per_m=300.0))
    player(rec, fake_match, still, 0.1)
    pg = rec.renderer.pg  # type: ignore[union-attr]
    img = to_rgb(pg.image.load(str(tmp_path / "frame_000003.png")))
    u, v = rec.renderer.view.pixel(0.0, -0.2)  # type: ignore[union-attr]
    assert tuple(int(c) for c in img[v, u]) in (style.PATH["away"], style.POLYGON)
    assert np.all(img == style.PATH["away"], axis=-1).sum() > 2 * 0.6 * 300  # 2 px x 0.6 m


def test_trail_keeps_trail_s(fake_match: Any, player: Callable[..., None]) -> None:
    rec = Recorder(fps=30, options=RenderOptions(trail_s=0.25))
    player(rec, fake_match, lambda t: (0.1 * t, 0.0), 1.0, end=False)
    ts = [t for t, _, _, _ in rec._trail]
    assert ts[-1] == pytest.approx(1.0) and ts[0] == pytest.approx(0.75)
    assert len(ts) == 16  # 0.25 s of 60 Hz snapshots, both ends included
    rec.close()


# --- heads-up strip -------------------------------------------------------------------------
def test_hud_reads_score_half_and_last_event(fake_match: Any) -> None:
    from render_support import make_snapshot

    fake_match.referee.score = {"home": 2, "away": 1}
    fake_match.referee.half = 2
    fake_match.events = [
        Event(0.0, EventKind.KICKOFF, "home"),
        Event(161.25, EventKind.GOAL_KICK, "away"),
    ]
    hud = hud_of(fake_match, make_snapshot(t=163.5))
    assert hud.lines() == ("HOME (red) 2 - 1 AWAY (blue)", "2nd half 02:43", "goal kick AWAY")
    later = hud_of(fake_match, make_snapshot(t=170.5))  # more than NOTE_S after the restart
    assert later.lines()[2] == ""
    assert (
        describe_event(Event(3.0, EventKind.FREE_BALL)) == "free ball: the ball stuck (stalemate)"
    )
    penalty = Event(9.0, EventKind.PENALTY, "away", {"reason": "defenders_in_goal_area"})
    assert describe_event(penalty) == "penalty to AWAY: two or more home defenders in the goal area"
    assert describe_event(Event(300.0, EventKind.HALF_TIME)) == "half time: the teams change ends"
    hud = hud_of(object(), make_snapshot(t=61.0))  # a match without referee or events
    assert hud.lines() == ("HOME (red) 0 - 0 AWAY (blue)", "1st half 01:01", "")
    assert hud.home_side == -1


def test_hud_text_changes_pixels_only_in_the_strip(config: Any) -> None:
    from render_support import make_snapshot

    from mirosot_sim.render.renderer import Hud

    r = Renderer.from_config(config)
    snap = make_snapshot(t=1.0)
    a = to_rgb(r.draw(snap, hud=Hud({"home": 0, "away": 0}, 1.0)))
    b = to_rgb(r.draw(snap, hud=Hud({"home": 1, "away": 0}, 1.0, 1, "GOAL home")))
    changed = np.nonzero(np.any(a != b, axis=-1))[0]
    assert changed.size > 0 and changed.max() < style.HUD_PX


# --- progress bar ---------------------------------------------------------------------------
def test_progress_bar_on_a_terminal_only(fake_match: Any, player: Callable[..., None]) -> None:
    fake_match.duration_s = 12.0
    tty, pipe = Tty(), io.StringIO()
    opts = RenderOptions(px_per_m=50.0)
    player(Recorder(fps=5, options=opts, progress=tty), fake_match, still, 12.0, camera_hz=10)
    player(Recorder(fps=5, options=opts, progress=pipe), fake_match, still, 12.0, camera_hz=10)
    out = tty.getvalue()
    assert pipe.getvalue() == ""
    assert out.count("\r") == 101 and out.endswith("100%   12.0/12.0 s\n")
    short = Tty()
    fake_match.duration_s = 2.0
    player(Recorder(fps=5, options=opts, progress=short), fake_match, still, 2.0, camera_hz=10)
    assert short.getvalue() == ""  # short recordings: no bar


def test_closing_note_on_stderr_unless_quiet(
    tmp_path: Path, fake_match: Any, player: Callable[..., None], capsys: pytest.CaptureFixture[str]
) -> None:
    player(Recorder(video=tmp_path / "a.mp4", verbose=True), fake_match, still, 0.2)
    player(Recorder(video=tmp_path / "b.mp4"), fake_match, still, 0.2)
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"mirosot-sim: wrote {tmp_path / 'a.mp4'} (7 frames at 30 fps, 800x668)\n"
