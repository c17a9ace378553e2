"""Drawing of a snapshot on an offscreen pygame Surface: state in, image out.

Field frame in metres (origin at the centre spot, x to the right towards the goal at +x, y up on
the screen), mapped to pixels by a :class:`~mirosot_sim.render.view.FieldView` at a configurable
scale (pixels per metre). The static field (walls, corner triangles, goal pockets, goal areas,
penalty areas on a field that has them (the middle league),
centre line and circle, marks, the goals in the colour of the team defending them, the legend
strip) is drawn once per end-assignment onto a background Surface that every frame starts from;
then, in this order: ball trail (in pieces, broken where the ball was placed), avoidance
margins, control polygons, paths, robots (team coloured squares with anti-aliased edges, a white
front stripe, a heading line that stops short of the id label, and the id), the ball, the
heads-up strip (``HOME (red) 3 - 1 AWAY (blue)`` in the teams' colours, the half and its clock
as mm:ss, the current restart and its reason).

The renderer only reads what it is given (a Snapshot, PathOverlays, a trail, a Hud) and keeps
no match state; the same inputs give the same pixels. No window is ever opened.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import Config, FieldConfig
from mirosot_sim.field import Field
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render import backend, style
from mirosot_sim.render.options import DEFAULT_WIDTH_PX, RenderOptions
from mirosot_sim.render.view import FieldView, px_per_m_for_width
from mirosot_sim.teams import AWAY, HOME, team_of

FloatArray = npt.NDArray[np.float64]
Surface = Any  # pygame.Surface; pygame is imported lazily
TEXT_CACHE_SIZE = 256
DISC_SIDES = 32
"""Sides of the polygon a filled circle (the ball) is drawn as."""
FILL_INSET_PX = 0.35
"""Filled polygons are moved this far inwards before pygame fills them at whole-pixel vertices:
pygame paints the pixels its edges touch, and at 0.35 px the painted area of a rotated square
averages the exact one (measured over random poses: 0.997, within -6 % / +7 %)."""


@dataclass(frozen=True, slots=True)
class Hud:
    """What the heads-up strip says: the teams (``colour_names``) with the score, the half and
    the time into it (s; the match time ``t_s`` when ``half_t_s`` is None), which end home
    defends (``home_side``: the goal at -1 or +1 x, swapped at half time) and ``note``, the
    current restart and its reason (None when there is none to show)."""

    score: Mapping[str, int]
    t_s: float
    half: int = 1
    note: str | None = None
    home_side: int = -1
    half_t_s: float | None = None
    colour_names: Mapping[str, str] = field(default_factory=lambda: {HOME: "red", AWAY: "blue"})

    def team_label(self, team: str) -> str:
        """``"HOME (red)"``."""
        colour = self.colour_names.get(team)
        return f"{team.upper()} ({colour})" if colour else team.upper()

    def score_text(self) -> str:
        return f" {self.score.get(HOME, 0)} - {self.score.get(AWAY, 0)} "

    def clock(self) -> str:
        """``"1st half 02:35"``: the half and the time into it as mm:ss."""
        t = self.t_s if self.half_t_s is None else self.half_t_s
        whole = max(0, int(t + 1e-6))
        ordinal = {1: "1st", 2: "2nd"}.get(self.half, f"{self.half}th")
        return f"{ordinal} half {whole // 60:02d}:{whole % 60:02d}"

    def lines(self) -> tuple[str, str, str]:
        """Left, middle and right text of the strip."""
        score = self.team_label(HOME) + self.score_text() + self.team_label(AWAY)
        return score, self.clock(), self.note or ""


def team_colours(names: Mapping[str, str] | None = None) -> dict[str, style.RGB]:
    """Drawing colours of the teams: the named ones where :data:`style.COLOUR_NAMES` knows the
    name, the defaults (home red, away blue) otherwise."""
    names = names or {}
    return {
        team: style.COLOUR_NAMES.get(str(names.get(team, "")).lower(), default)
        for team, default in style.TEAM.items()
    }


class Renderer:
    """Draws snapshots of one field at one scale; ``draw()`` returns the frame Surface."""

    def __init__(
        self,
        field: Field,
        robot_size_m: float,
        ball_radius_m: float,
        options: RenderOptions | None = None,
        colours: Mapping[str, style.RGB] | None = None,
    ) -> None:
        self.pg = pg = backend.pygame()
        self.field = field
        self.options = options = options or RenderOptions()
        self.colours = dict(colours or style.TEAM)
        #: How much bigger than at the default 800 px width text and lines are drawn.
        self.ui_scale = k = ui_scale(field.config, options)
        hud_px = px(style.HUD_PX, k) if options.shows("hud") else 0
        legend_px = px(style.LEGEND_PX, k) if options.legend else 0
        self.widths = {
            name: px(getattr(style, name), k)
            for name in (
                "LINE_PX",
                "PATH_PX",
                "POLYGON_PX",
                "POLYGON_VERTEX_PX",
                "MARGIN_PX",
                "TRAIL_PX",
                "HEADING_PX",
                "LEGEND_SWATCH_PX",
            )
        }
        if options.size is not None:
            self.view = FieldView.fit(field.config, *options.size, hud_px, legend_px)
        else:
            scale = options.scale(field.config)
            self.view = FieldView.for_field(field.config, scale, hud_px, legend_px)
        self.robot_size_m = robot_size_m
        self.ball_radius_m = ball_radius_m
        self.surface = pg.Surface(self.view.size, 0, 32)
        self._backgrounds: dict[int, Surface] = {}
        self._hud_font = pg.font.Font(None, px(style.HUD_FONT_PX, k))
        self._label_font = pg.font.Font(None, px(style.LABEL_FONT_PX, k))
        self._legend_font = pg.font.Font(None, px(style.LEGEND_FONT_PX, k))
        self._banner_font = pg.font.Font(None, px(style.BANNER_FONT_PX, k))
        self._text: dict[tuple[str, str], Surface] = {}
        #: Where the last heads-up strip put its pieces (pygame Rects by name), for tests.
        self.hud_spans: dict[str, Any] = {}
        self.banner_rect: Any = None
        # robot and ball outlines in their own frame (m), already moved FILL_INSET_PX inwards
        inset = FILL_INSET_PX / self.view.px_per_m
        h = robot_size_m / 2.0 - inset
        s = min(style.FRONT_STRIPE_M, robot_size_m / 2.0)
        e = 0.5 / self.view.px_per_m  # the stripe and heading stay half a pixel inside the body
        t = h - e
        self._square = np.array([[h, h], [-h, h], [-h, -h], [h, -h]])
        self._outline = self._square * (robot_size_m / 2.0 - 0.5 / self.view.px_per_m) / h
        self._stripe = np.array([[t, t], [h - s, t], [h - s, -t], [t, -t]])
        self._front_m = robot_size_m / 2.0 - 2.0 * e
        angles = np.linspace(0.0, 2.0 * np.pi, DISC_SIDES, endpoint=False)
        self._ball = (ball_radius_m - inset) * np.stack([np.cos(angles), np.sin(angles)], -1)
        self._heading_from_m = self._heading_start_m()
        self.background = self._background(-1)

    @classmethod
    def from_config(
        cls,
        config: Config,
        options: RenderOptions | None = None,
        colours: Mapping[str, style.RGB] | None = None,
    ) -> Renderer:
        return cls(
            Field(config.field),
            config.robot.size_m,
            config.ball.diameter_m / 2.0,
            options,
            colours,
        )

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in pixels, both even."""
        return self.view.size

    # --- per frame --------------------------------------------------------------------------
    def draw(
        self,
        snapshot: Snapshot,
        *,
        overlays: Sequence[PathOverlay] = (),
        trail: npt.ArrayLike | Sequence[npt.ArrayLike] | None = None,
        hud: Hud | None = None,
        home_side: int | None = None,
        banner: tuple[str, str] | None = None,
    ) -> Surface:
        """Draw one frame on ``self.surface`` (reused: copy it to keep it) and return it.

        ``trail``: an (N, 2) array of ball positions (m), or a sequence of them (pieces of the
        trail, drawn unjoined); ``home_side``: the end home defends (default the HUD's, else -1),
        which colours the goals; ``banner``: a card (title, line) over the middle of the field
        (a goal, half time, full time)."""
        pg, surf, opt = self.pg, self.surface, self.options
        side = home_side if home_side is not None else hud.home_side if hud is not None else -1
        surf.blit(self._background(side), (0, 0))
        if trail is not None and opt.shows("trail"):
            for piece in _pieces(trail):
                pts = self._px(piece)
                if len(pts) >= 2:
                    pg.draw.lines(surf, style.TRAIL, False, pts, self.widths["TRAIL_PX"])
        for ov in overlays:
            self._draw_overlay(surf, ov)
        self._draw_robots(surf, snapshot)
        ball = self._ball + snapshot.ball_position
        pg.draw.polygon(surf, style.BALL, self._px(ball))
        pg.draw.aalines(surf, style.BALL, True, self._subpx(ball))
        if hud is not None and opt.shows("hud"):
            self._draw_hud(surf, hud)
        if banner is not None:
            self._draw_banner(surf, *banner)
        return surf

    def _draw_banner(self, surf: Surface, title: str, line: str) -> None:
        """A dark card in the middle of the field: the title large, the line below it."""
        pg = self.pg
        big = self._banner_font.render(title, True, style.BANNER_TEXT)
        small = self._hud_text(line)
        pad = px(12, self.ui_scale)
        w = max(big.get_width(), small.get_width()) + 2 * pad
        h = big.get_height() + small.get_height() + 3 * pad
        cu, cv = (round(c) for c in self.view.to_px((0.0, 0.0)))
        card = pg.Surface((w, h), pg.SRCALPHA)
        card.fill((*style.BANNER_BACKGROUND, style.BANNER_ALPHA))
        surf.blit(card, (cu - w // 2, cv - h // 2))
        surf.blit(big, big.get_rect(midtop=(cu, cv - h // 2 + pad)))
        surf.blit(small, small.get_rect(midbottom=(cu, cv + h // 2 - pad)))
        self.banner_rect = pg.Rect(cu - w // 2, cv - h // 2, w, h)

    def rgb(self, surface: Surface | None = None) -> npt.NDArray[np.uint8]:
        """The frame as an (height, width, 3) uint8 RGB array (a copy)."""
        surface = self.surface if surface is None else surface
        return to_rgb(surface)

    def defending(self, side: int, home_side: int) -> str:
        """The team that defends the goal at ``side`` (+1/-1) when home defends ``home_side``."""
        return HOME if side == home_side else AWAY

    # --- pieces -----------------------------------------------------------------------------
    def _px(self, points: npt.ArrayLike) -> list[tuple[float, float]]:
        """Field points -> the whole-pixel coordinates pygame draws at (the pixel whose centre
        is nearest): pygame takes integer vertices as pixel centres."""
        p = np.rint(self.view.to_px(np.atleast_2d(np.asarray(points, dtype=float))) - 0.5)
        return [(u, v) for u, v in p.tolist()]

    def _subpx(self, points: npt.ArrayLike) -> list[tuple[float, float]]:
        """Field points -> unrounded pixel coordinates (pixel centres at whole numbers), for the
        anti-aliased outlines."""
        p = self.view.to_px(np.atleast_2d(np.asarray(points, dtype=float))) - 0.5
        return [(u, v) for u, v in p.tolist()]

    def _polygon(self, surf: Surface, colour: style.RGB, points: npt.ArrayLike) -> None:
        """Fill a polygon given in metres, painting about the pixels whose centres lie inside
        it (pygame also paints pixels its edges pass through: see ``FILL_INSET_PX``)."""
        inner = inset_polygon(np.asarray(points, dtype=float), FILL_INSET_PX / self.view.px_per_m)
        self.pg.draw.polygon(surf, colour, self._px(inner))

    def _rect(self, x0: float, y0: float, x1: float, y1: float) -> Any:
        """The pixels whose centres lie in a field rectangle (metres)."""
        (u0, v0), (u1, v1) = np.rint(self.view.to_px([(x0, y1), (x1, y0)]))
        return self.pg.Rect(int(u0), int(v0), int(u1 - u0), int(v1 - v0))

    def _background(self, home_side: int) -> Surface:
        """The static picture with the goals in the colours of the teams defending them."""
        got = self._backgrounds.get(home_side)
        if got is None:
            got = self.pg.Surface(self.view.size, 0, 32)
            self._draw_field(got)
            for side in (1, -1):
                team = self.defending(side, home_side)
                tint = tuple(int(c * style.GOAL_TINT) for c in self.colours[team])
                got.fill(tint, self._rect(*self.field.goal_rect(side)))
            if self.view.legend_px:
                self._draw_legend(got)
            self._backgrounds[home_side] = got
        return got

    def _draw_field(self, surf: Surface) -> None:
        pg, f, c = self.pg, self.field, self.field.config
        hl, hw, gw = f.half_length, f.half_width, f.goal_half_width
        wt, d = c.wall_thickness_m, c.goal_depth_m
        surf.fill(style.BACKGROUND)
        if self.view.hud_px:
            surf.fill(style.HUD_BACKGROUND, pg.Rect(0, 0, self.view.width, self.view.hud_px))
        surf.fill(style.WALL, self._rect(-hl - wt, -hw - wt, hl + wt, hw + wt))
        for side in (1, -1):  # the walls around the goal pockets
            x0, x1 = sorted((side * hl, side * (hl + d + wt)))
            surf.fill(style.WALL, self._rect(x0, -gw - wt, x1, gw + wt))
        self._polygon(surf, style.FIELD, f.boundary)
        lw = self.widths["LINE_PX"]
        pg.draw.line(surf, style.LINE, *self._px([(0.0, -hw), (0.0, hw)]), lw)
        centre = self._px((0.0, 0.0))[0]
        pg.draw.circle(surf, style.LINE, centre, self.view.length_px(c.centre_circle_radius_m), lw)
        pg.draw.circle(surf, style.LINE, centre, max(1.0, self.view.length_px(style.CENTRE_SPOT_M)))
        for side in (1, -1):
            pg.draw.rect(surf, style.LINE, self._rect(*f.goal_area_rect(side)), lw)
            if f.has_penalty_area:
                pg.draw.rect(surf, style.LINE, self._rect(*f.penalty_area_rect(side)), lw)
            pg.draw.line(surf, style.LINE, *self._px([(side * hl, -gw), (side * hl, gw)]), 1)
        marks = [f.penalty_mark(s) for s in (1, -1)]
        marks += [f.free_ball_mark((sx, sy)) for sx in (1, -1) for sy in (1, -1)]
        m = style.MARK_M
        for x, y in marks:
            pg.draw.line(surf, style.LINE, *self._px([(x - m, y), (x + m, y)]), 1)
            pg.draw.line(surf, style.LINE, *self._px([(x, y - m), (x, y + m)]), 1)

    def legend_entries(self) -> list[tuple[str, style.RGB]]:
        """What the legend strip names, in its order: the overlays shown, with their colours."""
        opt, out = self.options, []
        if opt.shows("paths"):
            out += [("home path", style.PATH[HOME]), ("away path", style.PATH[AWAY])]
        if opt.shows("polygons"):
            out += [("polygon", style.POLYGON), ("deviated polygon", style.DEVIATED_POLYGON)]
        if opt.shows("margins"):
            out.append(("avoidance margin", style.MARGIN))
        if opt.shows("trail"):
            out.append(("ball trail", style.TRAIL))
        return out

    def _draw_legend(self, surf: Surface) -> None:
        pg, top, h = self.pg, self.view.height - self.view.legend_px, self.view.legend_px
        surf.fill(style.LEGEND_BACKGROUND, pg.Rect(0, top, self.view.width, h))
        u, mid = px(style.HUD_PX // 3, self.ui_scale), top + h // 2
        sw = self.widths["LEGEND_SWATCH_PX"]
        for name, colour in self.legend_entries():
            pg.draw.line(surf, colour, (u, mid), (u + sw, mid), px(3, self.ui_scale))
            text = self._legend_font.render(name, True, style.LEGEND_TEXT)
            surf.blit(text, text.get_rect(midleft=(u + sw + 4, mid)))
            u += sw + 4 + text.get_width() + 12

    def _draw_overlay(self, surf: Surface, ov: PathOverlay) -> None:
        pg, opt = self.pg, self.options
        if opt.shows("margins"):
            for x, y, r in ov.margins:
                radius = max(1.0, self.view.length_px(r))
                pg.draw.circle(
                    surf, style.MARGIN, self._px((x, y))[0], radius, self.widths["MARGIN_PX"]
                )
        if opt.shows("polygons"):
            colour = style.DEVIATED_POLYGON if ov.margins else style.POLYGON
            for poly in ov.polygons:
                pts = self._px(poly)
                if len(pts) >= 2:
                    pg.draw.lines(surf, colour, False, pts, self.widths["POLYGON_PX"])
                for p in pts:
                    pg.draw.circle(surf, colour, p, self.widths["POLYGON_VERTEX_PX"])
        if opt.shows("paths"):
            pts = self._px(ov.path)
            if len(pts) >= 2:
                colour = style.PATH[team_of(ov.robot_id)]
                pg.draw.lines(surf, colour, False, pts, self.widths["PATH_PX"])

    def label_radius_px(self) -> float:
        """Radius (px) of the circle round the robot's centre that holds any id label."""
        w, h = self._label_font.size("0")
        widest = max(self._label_font.size(str(k))[0] for k in range(10))
        return 0.5 * float(np.hypot(max(w, widest), h))

    def _heading_start_m(self) -> float:
        """Where the heading line starts ahead of the centre (m): clear of the id label."""
        start = style.HEADING_FROM * self.robot_size_m
        if self.options.shows("ids"):
            clear = self.label_radius_px() + style.LABEL_GAP_PX + self.widths["HEADING_PX"] / 2.0
            start = max(start, clear / self.view.px_per_m)
        return start

    def _draw_robots(self, surf: Surface, snap: Snapshot) -> None:
        pg = self.pg
        pose = snap.robot_pose
        n = len(snap.robot_ids)
        c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
        rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)  # (N, 2, 2)
        shapes = np.concatenate([self._square, self._outline, self._stripe])  # (12, 2)
        ahead = np.stack([c, s], -1)
        points = np.concatenate(
            [
                np.einsum("nij,kj->nki", rot, shapes) + pose[:, None, :2],
                (pose[:, :2] + self._heading_from_m * ahead)[:, None],
                (pose[:, :2] + self._front_m * ahead)[:, None],
                pose[:, None, :2],
            ],
            axis=1,
        )  # (N, 15, 2): square, outline, stripe, heading from, front, centre
        exact = self.view.to_px(points.reshape(-1, 2)).reshape(n, -1, 2) - 0.5
        whole = np.rint(exact).tolist()  # pygame takes integer vertices as pixel centres
        outline = exact[:, 4:8].tolist()
        draw_heading = self._heading_from_m < self._front_m - 1.0 / self.view.px_per_m
        show_ids = self.options.shows("ids")
        for i, rid in enumerate(snap.robot_ids):
            team = team_of(rid)
            colour = self.colours[team]
            px = whole[i]
            pg.draw.polygon(surf, colour, px[0:4])
            pg.draw.aalines(surf, colour, True, outline[i])
            pg.draw.polygon(surf, style.ROBOT_FRONT, px[8:12])
            if draw_heading:
                pg.draw.line(surf, style.ROBOT_FRONT, px[12], px[13], self.widths["HEADING_PX"])
            if show_ids:
                label = self._label(team, rid[len(team) :] or rid)
                surf.blit(label, label.get_rect(center=px[14]))

    def _label(self, team: str, text: str) -> Surface:
        key = ("label:" + team, text)
        got = self._text.get(key)
        if got is None:
            got = self._label_font.render(text, True, style.ROBOT_LABEL)
            self._cache(key, got)
        return got

    def _hud_text(self, text: str, colour: style.RGB = style.HUD_TEXT) -> Surface:
        key = ("hud", f"{colour}{text}")
        got = self._text.get(key)
        if got is None:
            got = self._hud_font.render(text, True, colour)
            self._cache(key, got)
        return got

    def _cache(self, key: tuple[str, str], value: Surface) -> None:
        if len(self._text) >= TEXT_CACHE_SIZE:
            self._text = {k: v for k, v in self._text.items() if k[0] != "hud"}
        self._text[key] = value

    def _draw_hud(self, surf: Surface, hud: Hud) -> None:
        mid_v = self.view.hud_px // 2
        pad = self.view.hud_px // 3
        u = pad
        spans: dict[str, Any] = {}
        for name, text, colour in (
            (HOME, hud.team_label(HOME), self.colours[HOME]),
            ("score", hud.score_text(), style.HUD_TEXT),
            (AWAY, hud.team_label(AWAY), self.colours[AWAY]),
        ):
            img = self._hud_text(text, colour)
            spans[name] = rect = img.get_rect(midleft=(u, mid_v))
            surf.blit(img, rect)
            u = rect.right
        img = self._hud_text(hud.clock())
        spans["clock"] = rect = img.get_rect(center=(self.view.width // 2, mid_v))
        rect.left = max(rect.left, u + pad)
        surf.blit(img, rect)
        if hud.note:
            img = self._hud_text(hud.note, style.HUD_NOTE)
            spans["note"] = rect = img.get_rect(midright=(self.view.width - pad, mid_v))
            surf.blit(img, rect)
        self.hud_spans = spans


def px(size: float, k: float) -> int:
    """A size in pixels at the default frame width, at ``k`` times that."""
    return max(1, round(size * k))


def ui_scale(config: FieldConfig, options: RenderOptions) -> float:
    """How much bigger than at the default width (800 px) text and lines are drawn: the frame's
    scale over the default one, in quarter steps, never below 1."""
    base = px_per_m_for_width(config, DEFAULT_WIDTH_PX)
    if options.size is not None:
        ppm = FieldView.fit(config, *options.size, style.HUD_PX, style.LEGEND_PX).px_per_m
    else:
        ppm = options.scale(config)
    return max(1.0, round(4.0 * ppm / base) / 4.0)


def _pieces(trail: Any) -> list[FloatArray]:
    """A trail as its pieces: one (N, 2) array, or a sequence of them."""
    if isinstance(trail, np.ndarray) and trail.ndim == 2:
        return [trail]
    if isinstance(trail, (list, tuple)) and trail and np.ndim(trail[0]) == 1:
        return [np.asarray(trail, dtype=float)]  # a list of points
    return [np.asarray(p, dtype=float) for p in trail]


def inset_polygon(points: FloatArray, d: float) -> FloatArray:
    """A simple polygon (N x 2, either orientation) with every edge moved ``d`` inwards (mitred
    corners; ``d`` small against the edges)."""
    p = np.asarray(points, dtype=float)
    x, y = p[:, 0], p[:, 1]
    area2 = float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    edge = np.roll(p, -1, axis=0) - p  # edge i: vertex i -> i + 1
    edge /= np.linalg.norm(edge, axis=1, keepdims=True)
    inward = np.stack([-edge[:, 1], edge[:, 0]], -1) * (1.0 if area2 > 0 else -1.0)
    before, after = np.roll(inward, 1, axis=0), inward  # the normals of the edges at vertex i
    bisector = before + after
    scale = d / np.maximum(np.einsum("ij,ij->i", bisector, after), 1e-9)
    return np.asarray(p + bisector * scale[:, None])


def to_rgb(surface: Surface) -> npt.NDArray[np.uint8]:
    """A Surface as an (height, width, 3) uint8 RGB array (a copy)."""
    pg = backend.pygame()
    w, h = surface.get_size()
    data = pg.image.tobytes(surface, "RGB")
    return np.frombuffer(data, dtype=np.uint8).reshape(h, w, 3).copy()
