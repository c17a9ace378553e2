"""The live window of ``mirosot-sim watch`` (a match as it is played) and ``mirosot-sim replay``
(a recording): the video's picture (the same renderer, HUD and cards) in a pygame window, paced
at real time times a speed.

Pacing: while playing, simulated time is due at ``speed`` times the wall time since play last
(re)started; each pass of the loop plays every tick that is due (the match runs ahead of the
drawing, which is at most ``DRAW_HZ`` frames a second and skipped while the match catches up),
then draws the last one. Keys (:data:`KEYS_HELP`): space pause/resume, right arrow one camera
tick, shift+right one second, ``+``/``-`` speed, ``o`` overlays (all, paths only, none), ``h``
the heads-up strip, ``r`` restart with the same seed, ``n`` the next seed, ``s`` a PNG of the
window, Esc or closing the window quits. A click on a robot shows its id, command, plan (its
path and speed profile) and the pilot's state. While paused, the ball or a robot dragged with the
mouse is a placement: put on the match's timeline as a script command (so it plays exactly as
the printed ``script:`` line would), recorded as a ``replacement`` event.

Units: field metres and radians inside; the script lines say degrees as scenario files do.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mirosot_sim.errors import InputError
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render import backend, style
from mirosot_sim.render.captions import BANNER_KINDS, RESTART_KINDS, banner
from mirosot_sim.render.options import OVERLAYS, RenderOptions
from mirosot_sim.render.renderer import Hud, Renderer, px
from mirosot_sim.teams import BALL_ID

NO_DISPLAY = "no display: use --video or --replay"
DRAW_HZ = 60.0
"""The most frames a second the window draws."""
MAX_CATCH_UP_S = 0.25
"""Wall time the loop may spend playing due ticks before it draws (then it falls behind)."""
SPEEDS = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
KEYS_HELP = (
    "space pause | right: a tick, shift+right: 1 s | +/- speed | o overlays | h HUD | "
    "r restart | n next seed | s PNG | Esc quit | click a robot: its plan | "
    "drag the ball or a robot (paused): place it"
)
OVERLAY_CYCLE: tuple[frozenset[str], ...] = (
    frozenset(OVERLAYS),
    frozenset({"paths", "hud", "ids"}),
    frozenset({"hud"}),
)


def need_display() -> None:
    """An :class:`InputError` (exit 2, one line) where no window can open."""
    if not backend.has_display():
        raise InputError(NO_DISPLAY, source="DISPLAY", key="")


class Trail:
    """The ball's last ``trail_s`` seconds, in pieces broken where it was placed."""

    def __init__(self, trail_s: float, max_step_m: float) -> None:
        self.trail_s, self.max_step_m = trail_s, max_step_m
        self.samples: deque[tuple[float, float, float, int]] = deque()
        self.piece = 0

    def add(self, t_s: float, x: float, y: float, placed: bool) -> None:
        if self.samples:
            t0, x0, y0, _ = self.samples[-1]
            if placed or t_s < t0 or math.hypot(x - x0, y - y0) > self.max_step_m:
                self.piece += 1
        self.samples.append((t_s, x, y, self.piece))
        while self.samples and self.samples[0][0] < t_s - self.trail_s - 1e-9:
            self.samples.popleft()

    def clear(self) -> None:
        self.samples.clear()

    def pieces(self) -> list[np.ndarray]:
        out: dict[int, list[tuple[float, float]]] = {}
        for _, x, y, k in self.samples:
            out.setdefault(k, []).append((x, y))
        return [np.array(p) for p in out.values() if len(p) >= 2]


@dataclass
class Card:
    """A banner held on the screen: what it says, over which picture, until when (wall s)."""

    text: tuple[str, str]
    snapshot: Snapshot
    hud: Hud
    until: float


class Source:
    """What the window shows: a match being played or a recording (the subclasses)."""

    rate_hz: float
    robot_ids: tuple[str, ...]
    can_place = False

    def renderer(self, options: RenderOptions) -> Renderer:
        raise NotImplementedError

    @property
    def t_s(self) -> float:
        raise NotImplementedError

    @property
    def done(self) -> bool:
        raise NotImplementedError

    def snapshot(self) -> Snapshot:
        raise NotImplementedError

    def step(self) -> list[dict[str, Any]]:
        """One camera tick; the events it brought (``to_dict()`` form)."""
        raise NotImplementedError

    def overlays(self) -> list[PathOverlay]:
        return []

    def hud(self) -> Hud:
        raise NotImplementedError

    def restart(self, seed: int | None) -> None:
        raise NotImplementedError

    def robot_info(self, robot_id: str) -> tuple[list[str], list[float]]:
        """Lines about a robot and its plan's speed profile (m/s, evenly in time)."""
        return [robot_id], []

    def place(self, target: str, x: float, y: float, theta: float) -> str | None:
        """Put the ball or a robot there at the next tick; the script line that does it."""
        return None

    def finish(self) -> int:
        """Print what the source prints at the end; the exit status."""
        return 0


class Window:
    """The pygame window over a :class:`Source`; ``run()`` until the end or Esc."""

    def __init__(
        self,
        source: Source,
        options: RenderOptions | None = None,
        *,
        speed: float = 1.0,
        paused: bool = False,
        stay: bool = False,
        title: str = "mirosot-sim",
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.pg = pg = backend.pygame("watch")
        self.source = source
        self.options = options or RenderOptions()
        self.renderer = source.renderer(self.options)
        self.speed = float(speed)
        self.paused = paused
        self.stay = stay
        self.clock = clock
        self.font = pg.font.Font(None, px(18, self.renderer.ui_scale))
        w, h = self.renderer.size
        self.help_lines = _wrap(self.font, KEYS_HELP, w - 12)
        self.help_px = (len(self.help_lines) + 1) * self.font.get_linesize() + 4
        pg.display.init()
        self.screen = pg.display.set_mode((w, h + self.help_px))
        pg.display.set_caption(title)
        self.trail = Trail(self.options.trail_s, 3.0 / source.rate_hz)
        self.card: Card | None = None
        self.selected: str | None = None
        self.drag: tuple[str, float, float] | None = None  # target, x, y (m)
        self.script_lines: list[str] = []
        self.quit = False
        self.frames_drawn = 0
        self.played_s = 0.0  # simulated seconds played while not paused
        self.playing_wall_s = 0.0  # wall seconds spent playing (not paused, no card)
        self.max_lag_s = 0.0  # the most the match fell behind its due time while playing
        self._anchor: tuple[float, float] | None = None  # (wall, sim t) where play resumed
        self._wall_mark: float | None = None  # wall time of the last pass while playing
        self._press_at: tuple[float, float] = (0.0, 0.0)
        self._last_draw = -1.0
        self._add_trail(placed=True)

    # --- the loop ---------------------------------------------------------------------------
    def run(self) -> None:
        """Play until the source is done (then close, unless ``stay``) or the user quits."""
        while not self.quit:
            self.handle_events()
            self.advance()
            now = self.clock()
            if now - self._last_draw >= 1.0 / DRAW_HZ or self.paused:
                self.draw()
                self._last_draw = now
            if self.source.done and self.card is None and not self.stay:
                break
            if self.paused or (self.source.done and self.card is None):
                self.pg.time.wait(15)
        self.draw()

    def close(self) -> None:
        self.pg.display.quit()

    def advance(self) -> None:
        """Play the ticks that are due (none while paused or a card is held)."""
        now = self.clock()
        if self.card is not None:
            if now < self.card.until:
                return
            self.card = None
            self._anchor = None
        if self.paused or self.source.done:
            self._anchor = self._wall_mark = None
            return
        if self._wall_mark is not None:
            self.playing_wall_s += now - self._wall_mark
        self._wall_mark = now
        if self._anchor is None:
            self._anchor = (now, self.source.t_s)
            return
        wall0, sim0 = self._anchor
        due = sim0 + (now - wall0) * self.speed
        start = self.source.t_s
        while self.source.t_s + 0.5 / self.source.rate_hz < due and not self.source.done:
            self.tick()
            if self.card is not None:
                break
            if self.clock() - now > MAX_CATCH_UP_S:  # behind: draw, and pace from here
                self._anchor = (self.clock(), self.source.t_s)
                break
        self.played_s += self.source.t_s - start
        if self.card is None and not self.source.done:
            self.max_lag_s = max(self.max_lag_s, due - self.source.t_s - 1.0 / self.source.rate_hz)
        if self.card is not None:
            self._wall_mark = None

    def tick(self) -> None:
        """One camera tick, its events (a card for a goal, half time, full time), the trail."""
        before = self.source.snapshot()
        events = self.source.step()
        kinds = [str(e["kind"]) for e in events]
        self._add_trail(placed=any(k in RESTART_KINDS for k in kinds))
        for e in events:
            if str(e["kind"]) in BANNER_KINDS:
                hud = self.source.hud()
                text = banner(e, hud.score, hud.colour_names)
                assert text is not None
                shown = self.source.snapshot() if e["kind"] == "full_time" else before
                hold = 2.0 / max(1.0, self.speed)
                self.card = Card(text, shown, hud, self.clock() + hold)

    def step_ticks(self, n: int) -> None:
        """``n`` camera ticks at once (the arrow keys), paused or not; cards are not held."""
        for _ in range(n):
            if self.source.done:
                break
            self.tick()
        self.card = None
        self._anchor = None

    def _add_trail(self, placed: bool) -> None:
        snap = self.source.snapshot()
        x, y = (float(v) for v in snap.ball_position)
        self.trail.add(snap.t_s, x, y, placed)

    # --- input ------------------------------------------------------------------------------
    def handle_events(self) -> None:
        pg = self.pg
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.quit = True
            elif event.type == pg.KEYDOWN:
                self.key(event.key, event.mod, getattr(event, "unicode", ""))
            elif event.type == pg.MOUSEBUTTONDOWN and event.button == 1:
                self.press(*event.pos)
            elif event.type == pg.MOUSEMOTION and self.drag is not None:
                x, y = self.renderer.view.to_field(*event.pos)
                self.drag = (self.drag[0], x, y)
            elif event.type == pg.MOUSEBUTTONUP and event.button == 1:
                self.release(*event.pos)

    def key(self, key: int, mod: int = 0, text: str = "") -> None:
        pg = self.pg
        if key == pg.K_ESCAPE:
            self.quit = True
        elif key == pg.K_SPACE:
            self.paused = not self.paused
            self._anchor = None
        elif key == pg.K_RIGHT:
            self.step_ticks(round(self.source.rate_hz) if mod & pg.KMOD_SHIFT else 1)
        elif text == "+" or key in (pg.K_PLUS, pg.K_KP_PLUS, pg.K_EQUALS):
            self.set_speed(+1)
        elif text == "-" or key in (pg.K_MINUS, pg.K_KP_MINUS):
            self.set_speed(-1)
        elif key == pg.K_o:
            self.cycle_overlays()
        elif key == pg.K_h:
            shown = set(self.options.overlays) ^ {"hud"}
            self.set_overlays(frozenset(shown))
        elif key in (pg.K_r, pg.K_n):
            self.source.restart(None if key == pg.K_r else -1)
            self.trail.clear()
            self.card, self._anchor, self.selected = None, None, None
            self._add_trail(placed=True)
        elif key == pg.K_s:
            print(f"mirosot-sim: saved {self.save_png()}")

    def set_speed(self, direction: int) -> None:
        i = min(range(len(SPEEDS)), key=lambda j: abs(SPEEDS[j] - self.speed))
        self.speed = SPEEDS[min(max(i + direction, 0), len(SPEEDS) - 1)]
        self._anchor = None

    def cycle_overlays(self) -> None:
        now = frozenset(self.options.overlays)
        i = OVERLAY_CYCLE.index(now) if now in OVERLAY_CYCLE else -1
        self.set_overlays(OVERLAY_CYCLE[(i + 1) % len(OVERLAY_CYCLE)])

    def set_overlays(self, overlays: frozenset[str]) -> None:
        from dataclasses import replace

        self.options = replace(self.options, overlays=overlays)
        size = self.renderer.size
        self.renderer = self.source.renderer(self.options)
        if self.renderer.size != size:  # the HUD strip came or went
            self.screen = self.pg.display.set_mode(
                (self.renderer.size[0], self.renderer.size[1] + self.help_px)
            )

    def robot_at(self, u: float, v: float) -> str | None:
        """The ball or the robot under pixel (u, v), if any."""
        x, y = self.renderer.view.to_field(u, v)
        snap = self.source.snapshot()
        bx, by = snap.ball_position
        if math.hypot(x - bx, y - by) <= 2.0 * self.renderer.ball_radius_m:
            return BALL_ID
        reach = self.renderer.robot_size_m * 0.6
        best = None
        for rid, (rx, ry, _) in zip(snap.robot_ids, snap.robot_pose.tolist(), strict=True):
            d = math.hypot(x - rx, y - ry)
            if d <= reach and (best is None or d < best[0]):
                best = (d, rid)
        return best[1] if best else None

    def press(self, u: float, v: float) -> None:
        hit = self.robot_at(u, v)
        if hit is None:
            self.selected = None
            return
        if hit != BALL_ID:
            self.selected = hit
        if self.paused and self.source.can_place:
            x, y = self.renderer.view.to_field(u, v)
            self.drag = (hit, x, y)
            self._press_at = (u, v)

    def release(self, u: float, v: float) -> None:
        if self.drag is None:
            return
        target = self.drag[0]
        self.drag = None
        u0, v0 = self._press_at
        if math.hypot(u - u0, v - v0) < 3.0:
            return  # a click, not a drag
        x, y = self.renderer.view.to_field(u, v)
        snap = self.source.snapshot()
        theta = 0.0 if target == BALL_ID else float(snap.robot_pose[snap.index(target), 2])
        line = self.source.place(target, x, y, theta)
        if line is not None:
            self.script_lines.append(line)

    # --- drawing ----------------------------------------------------------------------------
    def draw(self) -> None:
        pg, r = self.pg, self.renderer
        card = self.card
        snap = card.snapshot if card is not None else self.source.snapshot()
        hud = card.hud if card is not None else self.source.hud()
        if self.drag is not None:
            snap = _moved(snap, *self.drag)
        overlays = self.source.overlays() if card is None else []
        surface = r.draw(
            snap,
            overlays=overlays,
            trail=self.trail.pieces() if self.options.shows("trail") else None,
            hud=hud if self.options.shows("hud") else None,
            home_side=hud.home_side,
            banner=card.text if card is not None else None,
        )
        self.screen.blit(surface, (0, 0))
        if self.selected is not None and self.selected in self.source.robot_ids:
            self._draw_info(snap, overlays)
        self._draw_help()
        pg.display.flip()
        self.frames_drawn += 1

    def _draw_help(self) -> None:
        pg, w, h = self.pg, *self.renderer.size
        self.screen.fill(style.LEGEND_BACKGROUND, pg.Rect(0, h, w, self.help_px))
        state = "paused" if self.paused else f"playing x{self.speed:g}"
        lines = [f"{state}   t = {self.source.t_s:.2f} s", *self.help_lines]
        step = self.font.get_linesize()
        for i, text in enumerate(lines):
            colour = style.HUD_NOTE if i == 0 else style.LEGEND_TEXT
            self.screen.blit(self.font.render(text, True, colour), (6, h + 2 + i * step))

    def _draw_info(self, snap: Snapshot, overlays: list[PathOverlay]) -> None:
        pg, r = self.pg, self.renderer
        rid = self.selected
        assert rid is not None
        lines, profile = self.source.robot_info(rid)
        x, y, _ = snap.robot_pose[snap.index(rid)]
        u, v = r.view.to_px((float(x), float(y)))
        ring = max(4, round(r.view.length_px(r.robot_size_m)))
        pg.draw.circle(self.screen, style.HUD_NOTE, (round(u), round(v)), ring, 2)
        for ov in overlays:
            if ov.robot_id == rid and len(ov.path) >= 2:
                pts = r.view.to_px(ov.path).tolist()
                pg.draw.lines(self.screen, style.HUD_NOTE, False, pts, px(3, r.ui_scale))
        imgs = [self.font.render(t, True, style.HUD_TEXT) for t in lines]
        line_h = self.font.get_linesize()
        chart_h = 3 * line_h if profile else 0
        w = max([i.get_width() for i in imgs] + [160]) + 12
        h = line_h * len(imgs) + chart_h + 12
        box = pg.Surface((w, h), pg.SRCALPHA)
        box.fill((0, 0, 0, 200))
        top = r.view.hud_px + 6
        self.screen.blit(box, (6, top))
        for i, img in enumerate(imgs):
            self.screen.blit(img, (12, top + 6 + i * line_h))
        if profile:
            vmax = max(max(profile), 1e-6)
            base = top + 6 + len(imgs) * line_h + chart_h - 2
            pts = [
                (12 + (w - 24) * i / max(1, len(profile) - 1), base - (chart_h - 6) * s / vmax)
                for i, s in enumerate(profile)
            ]
            if len(pts) >= 2:
                pg.draw.lines(self.screen, style.PATH["home"], False, pts, 2)

    def save_png(self, path: str | Path | None = None) -> Path:
        target = (
            Path(path) if path is not None else Path(f"mirosot-watch-{self.source.t_s:.2f}s.png")
        )
        self.pg.image.save(self.screen, str(target))
        return target

    def pace(self) -> dict[str, float]:
        """Simulated seconds played against the wall seconds spent playing (no pause, no card)."""
        wall = self.playing_wall_s
        return {
            "played_s": round(self.played_s, 3),
            "wall_s": round(wall, 3),
            "pace": round(self.played_s / wall, 3) if wall > 0 else 0.0,
            "speed": self.speed,
            "frames_drawn": self.frames_drawn,
            "max_lag_s": round(self.max_lag_s, 3),
        }


def _wrap(font: Any, text: str, width: int) -> list[str]:
    """``text`` in lines at most ``width`` pixels wide in ``font``, broken at ``|``."""
    lines: list[str] = []
    for part in (p.strip() for p in text.split("|")):
        if lines and font.size(lines[-1] + " | " + part)[0] <= width:
            lines[-1] += " | " + part
        else:
            lines.append(part)
    return lines


def _moved(snap: Snapshot, target: str, x: float, y: float) -> Snapshot:
    """The snapshot with the ball or one robot moved to (x, y) (a drag being shown)."""
    from dataclasses import replace

    if target == BALL_ID:
        return replace(snap, ball_position=np.array([x, y]))
    pose = snap.robot_pose.copy()
    i = snap.index(target)
    pose[i, 0], pose[i, 1] = x, y
    return replace(snap, robot_pose=pose)
