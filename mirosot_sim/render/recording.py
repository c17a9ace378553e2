"""A match's recording: every camera tick's robots and ball, the plans being followed, the score
and the referee's events, compact enough to keep (format ``mirosot-sim-recording`` version 1).

:class:`Capture` is the observer that records a match as it is played; :class:`Recording` holds
it, writes it as JSON (``to_json``; the HTML replay carries the same JSON inline) and reads it
back (``load``: a ``.json`` file or a replay ``.html``), and gives each tick as what the renderer
draws (:meth:`Recording.snapshot`, :meth:`Recording.overlays`, :meth:`Recording.hud`).

The format (docs/replays.md): positions are 16-bit integers in units of ``QUANTUM_M`` (0.1 mm,
so +-3.27 m), headings 16-bit in units of 2 pi / 65536 rad, little-endian, in base64: one row a
tick of x, y, theta for each robot of ``robot_ids`` then the ball's x, y. Tick k is at simulated
time ``t0_s + k / camera_rate_hz``. Paths (the plans being followed) are stored once each with
the spans of ticks during which a robot followed them; the heads-up strip's score, half and ends
as the ticks at which they changed.
"""

from __future__ import annotations

import base64
import bisect
import dataclasses
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from mirosot_sim.errors import InputError
from mirosot_sim.field import Field
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.render.captions import BANNER_KINDS, RESTART_KINDS, caption
from mirosot_sim.render.renderer import Hud
from mirosot_sim.render.view import field_extent_m

FORMAT = "mirosot-sim-recording"
VERSION = 1
QUANTUM_M = 1e-4
"""Position unit of the stored integers (m)."""
ANGLE_UNIT_RAD = 2.0 * math.pi / 65536.0
"""Heading unit of the stored integers (rad)."""
MAX_PATH_POINTS = 48
"""A stored path keeps at most this many of its points (evenly spread, both ends kept)."""
JSON_ID = "mirosot-recording"
"""The id of the ``<script type="application/json">`` element that holds a replay's recording."""

IntArray = npt.NDArray[np.int16]


def _b64(array: npt.NDArray[Any]) -> str:
    return base64.b64encode(np.ascontiguousarray(array).astype("<i2").tobytes()).decode("ascii")


def _unb64(text: str) -> IntArray:
    out: IntArray = np.frombuffer(base64.b64decode(text), dtype="<i2").astype(np.int16)
    return out


def _q(values: npt.ArrayLike) -> npt.NDArray[np.int16]:
    v = np.rint(np.asarray(values, dtype=float) / QUANTUM_M)
    out: IntArray = np.clip(v, -32768, 32767).astype(np.int16)
    return out


def _thin(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    n = len(points)
    if n <= MAX_PATH_POINTS:
        return points
    keep = np.unique(np.rint(np.linspace(0, n - 1, MAX_PATH_POINTS)).astype(int))
    out: npt.NDArray[np.float64] = points[keep]
    return out


def field_geometry(field_: Field, robot_size_m: float, ball_radius_m: float) -> dict[str, Any]:
    """What a replay page needs to draw the field (m): its outline, goals, goal areas, marks."""
    c = field_.config
    hx, hy = field_extent_m(c)
    return {
        "extent": [hx, hy],
        "half_length": field_.half_length,
        "half_width": field_.half_width,
        "goal_half_width": field_.goal_half_width,
        "goal_depth": c.goal_depth_m,
        "wall": c.wall_thickness_m,
        "boundary": np.round(field_.boundary, 5).tolist(),
        "goals": {str(s): list(field_.goal_rect(s)) for s in (1, -1)},
        "goal_areas": {str(s): list(field_.goal_area_rect(s)) for s in (1, -1)},
        "centre_circle": c.centre_circle_radius_m,
        "marks": [list(field_.penalty_mark(s)) for s in (1, -1)]
        + [list(field_.free_ball_mark((sx, sy))) for sx in (1, -1) for sy in (1, -1)],
        "robot_size": robot_size_m,
        "ball_radius": ball_radius_m,
    }


@dataclass
class Recording:
    """A recorded match (see the module docstring for the stored form)."""

    meta: dict[str, Any]
    poses: npt.NDArray[np.float64]  # (n, N, 3)
    ball: npt.NDArray[np.float64]  # (n, 2)
    events: list[dict[str, Any]]  # to_dict() form plus "tick" and "text"
    hud_changes: list[list[float]]  # [tick, home, away, half, home_side, half_start_s]
    paths: list[tuple[int, npt.NDArray[np.float64], list[list[float]]]] = field(
        default_factory=list
    )  # (robot index, points (K, 2), margins [[x, y, r], ...])
    spans: list[list[int]] = field(default_factory=list)  # [path index, first tick, last + 1]
    _by_robot: dict[int, tuple[list[int], list[tuple[int, int]]]] | None = field(
        default=None, repr=False, compare=False
    )

    # --- reading ----------------------------------------------------------------------------
    @property
    def ticks(self) -> int:
        return int(self.poses.shape[0])

    @property
    def rate_hz(self) -> float:
        return float(self.meta["camera_rate_hz"])

    @property
    def robot_ids(self) -> tuple[str, ...]:
        return tuple(self.meta["robot_ids"])

    def t_s(self, k: int) -> float:
        return float(self.meta["t0_s"]) + k / self.rate_hz

    def tick_at(self, t_s: float) -> int:
        """The last tick at or before ``t_s`` (clamped to the recording)."""
        k = math.floor((t_s - float(self.meta["t0_s"])) * self.rate_hz + 1e-6)
        return min(max(k, 0), self.ticks - 1)

    def snapshot(self, k: int) -> Snapshot:
        """Tick ``k`` as a Snapshot (positions as stored; velocities and wheels zero)."""
        n = len(self.robot_ids)
        zeros = np.zeros((n, 3))
        return Snapshot(
            t_s=self.t_s(k),
            robot_ids=self.robot_ids,
            robot_pose=self.poses[k],
            robot_velocity=zeros,
            wheel_speed=np.zeros((n, 2)),
            wheel_slip=np.zeros((n, 2, 2)),
            wheel_force_xy=np.zeros((n, 2, 2)),
            ball_position=self.ball[k],
            ball_velocity=np.zeros(2),
        )

    def overlays(self, k: int) -> list[PathOverlay]:
        """The plans followed at tick ``k`` (paths and margins; no control polygons)."""
        if self._by_robot is None:  # each robot's spans, in time order (one plan at a time)
            self._by_robot = {}
            for index, first, end in self.spans:
                robot = self.paths[index][0]
                self._by_robot.setdefault(robot, ([], []))
                self._by_robot[robot][0].append(first)
                self._by_robot[robot][1].append((end, index))
        out = []
        for robot, (firsts, rest) in self._by_robot.items():
            i = bisect.bisect_right(firsts, k) - 1
            if i < 0 or k >= rest[i][0]:
                continue
            _, points, margins = self.paths[rest[i][1]]
            out.append(
                PathOverlay(
                    self.robot_ids[robot],
                    points,
                    (),
                    tuple((float(x), float(y), float(r)) for x, y, r in margins),
                )
            )
        return out

    def hud(self, k: int, note_s: float) -> Hud:
        """The heads-up strip at tick ``k``; a restart's caption for ``note_s`` seconds."""
        state = self.hud_changes[0]
        for change in self.hud_changes:
            if change[0] > k:
                break
            state = change
        t = self.t_s(k)
        note = None
        for e in reversed(self.events):
            if e["tick"] <= k and e["kind"] in RESTART_KINDS:
                if t - float(e["t"]) <= note_s:
                    note = str(e["text"])
                break
        return Hud(
            score={"home": int(state[1]), "away": int(state[2])},
            t_s=t,
            half=int(state[3]),
            note=note,
            home_side=int(state[4]),
            half_t_s=t - float(state[5]),
            colour_names=dict(self.meta["colours"]),
        )

    def placed_ticks(self) -> set[int]:
        """Ticks at which the referee placed the ball (the trail breaks there)."""
        return {int(e["tick"]) for e in self.events if e["kind"] in RESTART_KINDS}

    def banners(self) -> list[dict[str, Any]]:
        """The goals, half times and full time: their events."""
        return [e for e in self.events if e["kind"] in BANNER_KINDS]

    # --- writing ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        n = len(self.robot_ids)
        rows = np.empty((self.ticks, 3 * n + 2), dtype=np.int16)
        if n:
            rows[:, 0 : 3 * n : 3] = _q(self.poses[:, :, 0])
            rows[:, 1 : 3 * n : 3] = _q(self.poses[:, :, 1])
            wrapped = np.mod(self.poses[:, :, 2] + math.pi, 2.0 * math.pi) - math.pi
            rows[:, 2 : 3 * n : 3] = np.clip(
                np.rint(wrapped / ANGLE_UNIT_RAD), -32768, 32767
            ).astype(np.int16)
        rows[:, 3 * n :] = _q(self.ball)
        points = [_q(p) for _, p, _ in self.paths]
        flat = np.concatenate([p.reshape(-1) for p in points]) if points else np.zeros(0)
        table, offset = [], 0
        for (robot, p, margins), _ in zip(self.paths, points, strict=True):
            table.append([robot, offset, len(p), [[round(v, 4) for v in m] for m in margins]])
            offset += len(p)
        return {
            "format": FORMAT,
            "version": VERSION,
            "meta": self.meta,
            "quantum_m": QUANTUM_M,
            "angle_unit_rad": ANGLE_UNIT_RAD,
            "ticks": self.ticks,
            "states": _b64(rows),
            "events": self.events,
            "hud": self.hud_changes,
            "path_points": _b64(flat),
            "paths": table,
            "spans": self.spans,
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), separators=(",", ":"), allow_nan=False)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "<recording>") -> Recording:
        if data.get("format") != FORMAT:
            raise InputError(f"not a {FORMAT} file", source=source, key="format")
        if data.get("version") != VERSION:
            raise InputError(
                f"recording version {data.get('version')!r}; this mirosot-sim reads {VERSION}",
                source=source,
                key="version",
            )
        try:
            meta = dict(data["meta"])
            n = len(meta["robot_ids"])
            ticks = int(data["ticks"])
            rows = _unb64(data["states"]).reshape(ticks, 3 * n + 2).astype(float)
            poses = np.empty((ticks, n, 3))
            poses[:, :, 0] = rows[:, 0 : 3 * n : 3] * QUANTUM_M
            poses[:, :, 1] = rows[:, 1 : 3 * n : 3] * QUANTUM_M
            poses[:, :, 2] = rows[:, 2 : 3 * n : 3] * ANGLE_UNIT_RAD
            ball = rows[:, 3 * n :] * QUANTUM_M
            flat = _unb64(data["path_points"]).astype(float) * QUANTUM_M
            paths = [
                (int(r), flat[2 * o : 2 * (o + c)].reshape(c, 2), [list(m) for m in ms])
                for r, o, c, ms in data["paths"]
            ]
            return cls(
                meta=meta,
                poses=poses,
                ball=ball,
                events=[dict(e) for e in data["events"]],
                hud_changes=[list(h) for h in data["hud"]],
                paths=paths,
                spans=[[int(v) for v in s] for s in data["spans"]],
            )
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"a damaged recording ({exc})", source=source, key="states") from None

    def save(self, path: str | Path) -> Path:
        """Write the recording: an HTML replay for ``.html``, else the JSON."""
        from mirosot_sim.atomic import write_text_atomic

        path = Path(path)
        if path.suffix.lower() in (".html", ".htm"):
            from mirosot_sim.render.replay_page import replay_html

            text = replay_html(self)
        else:
            text = self.to_json()
        write_text_atomic(path, text)
        return path


def load(path: str | Path) -> Recording:
    """A recording from a ``.json`` file or from a replay page (``.html``)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read it ({exc.strerror})", source=str(p), key="FILE") from None
    except UnicodeDecodeError:
        raise InputError("not a recording (not text)", source=str(p), key="FILE") from None
    if p.suffix.lower() in (".html", ".htm") or text.lstrip().startswith("<"):
        found = re.search(
            rf'<script type="application/json" id="{JSON_ID}">(.*?)</script>', text, re.S
        )
        if found is None:
            raise InputError("no recording in this page", source=str(p), key="FILE")
        text = found.group(1)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"not JSON: {exc.msg}", source=str(p), key="FILE", line=exc.lineno
        ) from None
    if not isinstance(data, dict):
        raise InputError("not a recording", source=str(p), key="FILE")
    return Recording.from_dict(data, str(p))


class Capture:
    """An Observer that records the match it watches; ``recording()`` is the result so far."""

    def __init__(self) -> None:
        self._rows: list[npt.NDArray[np.float64]] = []
        self._balls: list[npt.NDArray[np.float64]] = []
        self._events: list[dict[str, Any]] = []
        self._seen = 0
        self._hud: list[list[float]] = []
        self._paths: list[tuple[int, npt.NDArray[np.float64], list[list[float]]]] = []
        self._spans: list[list[int]] = []
        self._open: dict[int, tuple[Any, int]] = {}  # robot -> (its points array, span index)
        self.meta: dict[str, Any] = {}

    def on_start(self, match: Any) -> None:
        from mirosot_sim.render.recorder import colour_names

        if self.meta:  # a restarted match: record it afresh
            Capture.__init__(self)
        cfg = match.config
        self.meta = {
            "scenario": match.scenario.name,
            "seed": int(match.seed),
            "camera_rate_hz": float(cfg.physics.camera_rate_hz),
            "t0_s": float(match.snapshot.t_s),
            "duration_s": float(match.duration_s),
            "robot_ids": list(match.robot_ids),
            "colours": colour_names(match),
            "field": field_geometry(match.field, cfg.robot.size_m, cfg.ball.diameter_m / 2.0),
            "field_config": dataclasses.asdict(cfg.field),
        }
        self.on_tick(match, match.snapshot)

    def on_tick(self, match: Any, snapshot: Snapshot) -> None:
        k = len(self._rows)
        self._rows.append(snapshot.robot_pose.copy())
        self._balls.append(np.array(snapshot.ball_position, dtype=float))
        events = match.events
        for i in range(self._seen, len(events)):
            e = events[i].to_dict()
            e["tick"] = k
            e["text"] = caption(events, i)
            self._events.append(e)
        self._seen = len(events)
        self._hud_state(match, k)
        self._plans(match, k)

    def on_end(self, match: Any, result: Any) -> None:
        self.meta["result"] = {
            "score": dict(result.score),
            "sim_time_s": float(result.sim_time_s),
            "digest": result.digest,
            "error": result.error,
        }

    def _hud_state(self, match: Any, k: int) -> None:
        ref = match.referee
        start = getattr(ref.clock, "half_start_s", 0.0)
        state = [
            k,
            int(ref.score.get("home", 0)),
            int(ref.score.get("away", 0)),
            int(ref.half),
            int(ref.home_side),
            float(start),
        ]
        if not self._hud or self._hud[-1][1:] != state[1:]:
            self._hud.append(state)

    def _plans(self, match: Any, k: int) -> None:
        index = {rid: i for i, rid in enumerate(match.robot_ids)}
        now: set[int] = set()
        for ov in match.overlays():
            robot = index[ov.robot_id]
            now.add(robot)
            got = self._open.get(robot)
            if got is not None and got[0] is ov.path:
                self._spans[got[1]][2] = k + 1
                continue
            self._paths.append(
                (robot, _thin(np.asarray(ov.path, dtype=float)), [list(m) for m in ov.margins])
            )
            self._spans.append([len(self._paths) - 1, k, k + 1])
            self._open[robot] = (ov.path, len(self._spans) - 1)
        for robot in [r for r in self._open if r not in now]:
            del self._open[robot]

    def recording(self) -> Recording:
        n = len(self.meta.get("robot_ids", ()))
        poses = np.stack(self._rows) if self._rows else np.zeros((0, n, 3))
        balls = np.stack(self._balls) if self._balls else np.zeros((0, 2))
        return Recording(
            meta=dict(self.meta),
            poses=poses,
            ball=balls,
            events=list(self._events),
            hud_changes=[list(h) for h in self._hud] or [[0, 0, 0, 1, -1, 0.0]],
            paths=list(self._paths),
            spans=[list(s) for s in self._spans],
        )


class ReplayWriter(Capture):
    """A Capture that saves its recording when the match ends (``run --replay FILE``): an HTML
    replay for ``.html``, the JSON recording otherwise. ``seconds``: how long the last save
    took (wall clock, outside the match)."""

    def __init__(self, path: str | Path, *, verbose: bool = False) -> None:
        super().__init__()
        self.path = Path(path)
        self.verbose = verbose
        self.seconds = 0.0

    def on_end(self, match: Any, result: Any) -> None:
        import sys
        import time

        super().on_end(match, result)
        t0 = time.perf_counter()
        self.recording().save(self.path)
        self.seconds = time.perf_counter() - t0
        if self.verbose:
            size = self.path.stat().st_size
            print(
                f"mirosot-sim: wrote {self.path} ({size / 1e6:.2f} MB, "
                f"{len(self._rows)} ticks, in {self.seconds:.2f} s)",
                file=sys.stderr,
            )
