"""The recording observer: renders a match's snapshots to frames at a fixed frame rate.

Frame clock: frame k shows simulated time k / fps (s). The match calls ``on_tick`` at every
camera tick (60 Hz by default) with the snapshot at ``snapshot.t_s``; each call emits every frame
that is due (k / fps <= t_s + ``TIME_TOLERANCE_S``), drawn from that latest snapshot, so a
recording of T simulated seconds has floor(T * fps) + 1 frames (frame 0 is the t = 0 snapshot
that ``on_start`` finds as ``match.snapshot``), plus ``hold_frames`` (2 s of video) for each
goal, half time and full time: their card over the picture before the referee placed the robots
(the video holds frames; the match's clock is not changed). When the camera rate is a multiple
of fps, frame k shows exactly the snapshot at k / fps until the first card.

The recorder only reads the match (snapshots, ``match.overlays()`` when the match has it, the
referee's score, half, half clock and ends, the events, the scenario's team colours); the match
plays the same with or without it. The heads-up strip shows the latest restart (kick-off, goal,
penalty, goal kick, free ball, half time) with its reason in words
(:mod:`~mirosot_sim.render.captions`) for ``NOTE_S`` seconds. The ball trail
is kept in pieces: a new piece starts where the referee placed the ball (a restart event) or where
the ball moved further in one tick than ``TELEPORT_SPEED_MPS`` allows, so no line joins a goal
to the centre spot. It always
finalises its sinks: in ``on_end`` (the match calls it after an error or Ctrl-C too), when an
exception passes through it, or through ``close()`` / ``with Recorder(...)`` for callers that
drive it themselves.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections import deque
from pathlib import Path
from types import TracebackType
from typing import Any, Self, TextIO

import numpy as np

from mirosot_sim.errors import InputError, interruptions_deferred
from mirosot_sim.match.clock import TIME_TOLERANCE_S
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render import backend
from mirosot_sim.render.captions import BANNER_KINDS, banner, caption
from mirosot_sim.render.options import RenderOptions, parse_overlays, parse_size
from mirosot_sim.render.renderer import Hud, Renderer, team_colours
from mirosot_sim.render.sinks import CODECS, FrameSink, Mp4Sink, PngSink

DEFAULT_FPS = 30
"""Frame rate of a recording when ``--fps`` is not given (frames per simulated second)."""
PROGRESS_MIN_S = 10.0
"""A progress bar is shown (on a terminal) for recordings of at least this many simulated s."""
PROGRESS_BAR_CHARS = 30
PATH_OVERLAYS = ("paths", "polygons", "margins")
NOTE_S = 4.0
"""Seconds of simulated time a restart stays in the heads-up strip."""
TELEPORT_SPEED_MPS = 3.0
"""A ball sample further from the last one than this speed allows in one tick starts a new
piece of the trail (twice the default robots' top speed: only a placement moves it so far)."""
PLACING_EVENTS = frozenset(
    {"kickoff", "goal", "free_ball", "goal_kick", "penalty", "half_time", "full_time"}
)
HOLD_S = 2.0
"""Seconds of video a goal, half-time or full-time card is held before play goes on (frames
added to the video; the match's clock is not changed)."""


class Progress:
    """A one-line progress bar on a terminal stream, redrawn when the percentage changes."""

    def __init__(self, stream: TextIO, total_s: float) -> None:
        self.stream, self.total_s = stream, total_s
        self._percent = -1

    def update(self, t_s: float) -> None:
        percent = min(100, int(100.0 * t_s / self.total_s))
        if percent == self._percent:
            return
        self._percent = percent
        done = PROGRESS_BAR_CHARS * percent // 100
        bar = "#" * done + "." * (PROGRESS_BAR_CHARS - done)
        self.stream.write(f"\rrecording [{bar}] {percent:3d}% {t_s:6.1f}/{self.total_s:.1f} s")
        self.stream.flush()

    def finish(self) -> None:
        if self._percent >= 0:
            self.stream.write("\n")
            self.stream.flush()
            self._percent = -1


def describe_event(event: Any) -> str:
    """``"penalty to AWAY: two or more home defenders in the goal area"``: one Event in words
    (:func:`~mirosot_sim.render.captions.caption`; a kick-off alone reads as the start)."""
    return caption([event], 0)


def colour_names(match: Any) -> dict[str, str]:
    """The teams' colour names from the match's scenario (``teams.home.colour``), else red and
    blue."""
    teams = getattr(getattr(match, "scenario", None), "teams", None) or {}
    out = {"home": "red", "away": "blue"}
    for team, spec in teams.items():
        colour = getattr(spec, "colour", None)
        if colour:
            out[str(team)] = str(colour)
    return out


def hud_of(match: Any, snapshot: Snapshot) -> Hud:
    """Score, half, its clock, ends and the current restart of a match (any object with
    ``referee`` and ``events``; without a referee: 0 - 0, first half, home at -x)."""
    referee = getattr(match, "referee", None)
    score = referee.score if referee is not None else {}
    half = int(getattr(referee, "half", 1)) if referee is not None else 1
    home_side = int(getattr(referee, "home_side", -1)) if referee is not None else -1
    clock = getattr(referee, "clock", None)
    start = getattr(clock, "half_start_s", None)
    half_t = snapshot.t_s - float(start) if isinstance(start, (int, float)) else None
    events = getattr(match, "events", None) or ()
    note = None
    for i in range(len(events) - 1, -1, -1):
        e = events[i]
        if str(getattr(e.kind, "value", e.kind)) in PLACING_EVENTS:
            if snapshot.t_s - e.t_s <= NOTE_S:
                note = caption(events, i)
            break
    return Hud(
        score=score,
        t_s=snapshot.t_s,
        half=half,
        note=note,
        home_side=home_side,
        half_t_s=half_t,
        colour_names=colour_names(match),
    )


class Recorder:
    """An Observer that records a match to an MP4 (``video``) and/or PNG frames (``frames``).

    ``encoder``: keyword arguments for :class:`~mirosot_sim.render.sinks.Mp4Sink` (preset, crf,
    threads). ``progress``: a stream for the progress bar (shown only when it is a terminal);
    ``verbose``: say on stderr what was written.
    """

    def __init__(
        self,
        *,
        video: str | Path | None = None,
        frames: str | Path | None = None,
        fps: int = DEFAULT_FPS,
        options: RenderOptions | None = None,
        encoder: dict[str, Any] | None = None,
        progress: TextIO | None = None,
        verbose: bool = False,
        hold_s: float = HOLD_S,
    ) -> None:
        if fps <= 0:
            raise ValueError(f"fps must be > 0, got {fps}")
        self.video = Path(video) if video is not None else None
        self.frames_dir = Path(frames) if frames is not None else None
        self.fps = int(fps)
        self.options = options or RenderOptions()
        self.encoder = dict(encoder or {})
        self.progress_stream = progress
        self.verbose = verbose
        self.renderer: Renderer | None = None
        self.sinks: list[FrameSink] = []
        self.frames_written = 0
        self.closed = False
        self._next_k = 0
        self._drawn_t: float | None = None
        self._trail: deque[tuple[float, float, float, int]] = deque()  # t, x, y, piece
        self._piece = 0
        self._events_seen = 0
        self._progress: Progress | None = None
        self.hold_frames = max(0, round(hold_s * self.fps))
        self.held_frames = 0  # frames added for the cards
        self._previous: Snapshot | None = None
        self._cards_seen = 0

    # --- Observer ---------------------------------------------------------------------------
    def on_start(self, match: Any) -> None:
        self._guarded(self._start, match)
        snapshot = getattr(match, "snapshot", None)
        if snapshot is not None:
            self.on_tick(match, snapshot)

    def on_tick(self, match: Any, snapshot: Snapshot) -> None:
        self._guarded(self._tick, match, snapshot)

    def on_end(self, match: Any, result: Any) -> None:
        self.close()

    # --- closing ----------------------------------------------------------------------------
    def close(self) -> None:
        """Finalise every sink (idempotent); the first error is raised once all are closed."""
        if self.closed:
            return
        self.closed = True
        error: BaseException | None = None
        for sink in self.sinks:
            try:
                sink.close()
            except BaseException as exc:
                error = error or exc
        if self._progress is not None:
            self._progress.finish()
        if error is not None:
            raise error
        if self.verbose and self.sinks:
            where = [str(p) for p in (self.video, self.frames_dir) if p is not None]
            w, h = self.renderer.size if self.renderer is not None else (0, 0)
            print(
                f"mirosot-sim: wrote {' and '.join(where)} "
                f"({self.frames_written} frames at {self.fps} fps, {w}x{h})",
                file=sys.stderr,
            )

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # --- inside -----------------------------------------------------------------------------
    def _guarded(self, fn: Any, *args: Any) -> None:
        try:
            fn(*args)
        except BaseException:
            self.close()  # a complete file even when the match stops here
            raise

    def _start(self, match: Any) -> None:
        if self.renderer is not None:
            return
        if self.closed:
            raise ValueError("this Recorder is closed")
        colours = team_colours(colour_names(match))
        self.renderer = renderer = Renderer.from_config(match.config, self.options, colours)
        # a stop signal while a sink opens waits until it is in ``sinks``, which close() finalises
        with interruptions_deferred():
            if self.video is not None:
                self.sinks.append(Mp4Sink(self.video, self.fps, renderer.size, **self.encoder))
            if self.frames_dir is not None:
                self.sinks.append(PngSink(self.frames_dir))
        total = getattr(match, "duration_s", None)
        stream = self.progress_stream
        if stream is not None and total and total >= PROGRESS_MIN_S and _is_tty(stream):
            self._progress = Progress(stream, float(total))

    def _tick(self, match: Any, snapshot: Snapshot) -> None:
        if self.renderer is None:
            self._start(match)
        if self.closed:
            return
        t = snapshot.t_s
        self._hold_cards(match, snapshot)
        self._add_to_trail(match, snapshot)
        while self._trail and self._trail[0][0] < t - self.options.trail_s - TIME_TOLERANCE_S:
            self._trail.popleft()
        while self._next_k / self.fps <= t + TIME_TOLERANCE_S:
            surface = self._draw(match, snapshot)
            self._write(surface)
            self._next_k += 1
        if self._progress is not None:
            self._progress.update(t)
        self._previous = snapshot

    def _write(self, surface: Any) -> None:
        for sink in self.sinks:
            sink.write(surface, self.frames_written)
        self.frames_written += 1

    def _hold_cards(self, match: Any, snapshot: Snapshot) -> None:
        """A goal, half time or full time since the last tick: its card over the picture before
        the referee placed the robots (the last one, for full time), held ``hold_frames``."""
        events = getattr(match, "events", None) or ()
        new = events[self._cards_seen :]
        self._cards_seen = len(events)
        if not self.hold_frames or self.renderer is None:
            return
        first = len(events) - len(new)
        for i, e in enumerate(new, first):
            kind = str(getattr(e.kind, "value", e.kind))
            if kind not in BANNER_KINDS:
                continue
            shown = snapshot if kind == "full_time" or self._previous is None else self._previous
            hud = dataclasses.replace(hud_of(match, snapshot), note=caption(events, i))
            card = banner(e, hud.score, hud.colour_names)
            surface = self._draw(match, shown, card, hud)
            for _ in range(self.hold_frames):
                self._write(surface)
            self.held_frames += self.hold_frames
            self._drawn_t = None

    def _add_to_trail(self, match: Any, snapshot: Snapshot) -> None:
        """Append the ball's position; a restart since the last sample or a jump starts a new
        piece."""
        x, y = (float(v) for v in snapshot.ball_position)
        events = getattr(match, "events", None) or ()
        placed = any(
            str(getattr(e.kind, "value", e.kind)) in PLACING_EVENTS
            for e in events[self._events_seen :]
        )
        self._events_seen = len(events)
        if self._trail:
            _, x0, y0, _ = self._trail[-1]
            if placed or math.hypot(x - x0, y - y0) > _max_step_m(match):
                self._piece += 1
        self._trail.append((snapshot.t_s, x, y, self._piece))

    def trail_pieces(self) -> list[np.ndarray]:
        """The ball trail now: (N, 2) arrays of positions (m), oldest first, one per piece of at
        least two samples."""
        pieces: dict[int, list[tuple[float, float]]] = {}
        for _, x, y, k in self._trail:
            pieces.setdefault(k, []).append((x, y))
        return [np.array(p) for p in pieces.values() if len(p) >= 2]

    def _draw(
        self,
        match: Any,
        snapshot: Snapshot,
        card: tuple[str, str] | None = None,
        hud: Hud | None = None,
    ) -> Any:
        renderer = self.renderer
        assert renderer is not None
        if card is None and self._drawn_t == snapshot.t_s:  # fps above the camera rate
            return renderer.surface
        opt = self.options
        overlays: list[Any] = []
        source = getattr(match, "overlays", None)
        if callable(source) and any(opt.shows(o) for o in PATH_OVERLAYS):
            overlays = list(source())
        trail = self.trail_pieces() if opt.shows("trail") else None
        hud = hud or hud_of(match, snapshot)
        home_side = hud.home_side
        surface = renderer.draw(
            snapshot,
            overlays=overlays,
            trail=trail,
            hud=hud if opt.shows("hud") else None,
            home_side=home_side,
            banner=card,
        )
        self._drawn_t = snapshot.t_s
        return surface


def _max_step_m(match: Any) -> float:
    """The furthest the ball may move in one camera tick without starting a new trail piece."""
    rate = getattr(getattr(getattr(match, "config", None), "physics", None), "camera_rate_hz", 60)
    return TELEPORT_SPEED_MPS / float(rate)


def _is_tty(stream: TextIO) -> bool:
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


def recorder_from_args(args: argparse.Namespace, *, quiet: bool = False) -> Recorder:
    """The Recorder for ``mirosot-sim run --video/--frames/--fps/--overlay/--size/--scale/--crf/
    --keyframes``.

    Checks the arguments and the render extra before the match starts: a bad value or a
    missing package is an :class:`InputError` (one line). ``quiet``: no progress bar, no
    closing note (``--json``).
    """
    video = getattr(args, "video", None)
    frames = getattr(args, "frames", None)
    overlays = parse_overlays(getattr(args, "overlay", None))
    fps = getattr(args, "fps", None) or DEFAULT_FPS
    backend.pygame("--video" if video else "--frames")
    if video:
        av = backend.av("--video")
        if not any(c in av.codecs_available for c in CODECS):
            raise InputError(
                "this PyAV build has no H.264 encoder (libx264)",
                source="<command line>",
                key="--video",
            )
        parent = Path(video).parent
        if not parent.is_dir():
            raise InputError(
                f"directory {str(parent)!r} does not exist", source="<command line>", key="--video"
            )
        if Path(video).is_dir():
            raise InputError(
                f"{video!r} is a directory, not a file", source="<command line>", key="--video"
            )
    if frames and Path(frames).exists() and not Path(frames).is_dir():
        raise InputError(
            f"{frames!r} exists and is not a directory", source="<command line>", key="--frames"
        )
    size_text = getattr(args, "size", None)
    scale = getattr(args, "scale", None)
    if size_text and scale:
        raise InputError("give --size or --scale, not both", source="<command line>", key="--size")
    encoder: dict[str, Any] = {}
    if getattr(args, "crf", None) is not None:
        encoder["crf"] = int(args.crf)
    if getattr(args, "keyframes", None) is not None:
        encoder["keyint_s"] = float(args.keyframes)
    options = RenderOptions(
        overlays=overlays,
        px_per_m=float(scale) if scale else None,
        size=parse_size(size_text) if size_text else None,
    )
    return Recorder(
        video=video,
        frames=frames,
        fps=int(fps),
        options=options,
        encoder=encoder,
        progress=None if quiet else sys.stderr,
        verbose=not quiet,
    )
