"""Trace writer: one CSV row per camera tick per object, ``t,id,x,y,theta,vx,vy,omega`` (SI units,
``theta`` wrapped to (-pi, pi]).

An observer: it reads snapshots and never changes the match. Rows are written as the match goes,
so a match that ends early still leaves a complete trace up to that tick.
"""

from __future__ import annotations

from pathlib import Path
from typing import IO, TYPE_CHECKING

from mirosot_sim.geometry import wrap_heading
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import BALL_ID

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match, MatchResult

HEADER = "t,id,x,y,theta,vx,vy,omega\n"


class TraceWriter:
    """Writes the ground-truth trace of a match to a CSV file."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._file: IO[str] | None = None

    def on_start(self, match: Match) -> None:
        self._file = self.path.open("w", encoding="utf-8", newline="")
        self._file.write(HEADER)
        self.on_tick(match, match.snapshot)

    def on_tick(self, match: Match, snapshot: Snapshot) -> None:
        f = self._file
        if f is None:
            return
        t = f"{snapshot.t_s:.6f}"
        rows = []
        for rid, (x, y, th), (vx, vy, w) in zip(
            snapshot.robot_ids, snapshot.robot_pose, snapshot.robot_velocity, strict=True
        ):
            th = wrap_heading(th)
            rows.append(f"{t},{rid},{x:.6f},{y:.6f},{th:.6f},{vx:.6f},{vy:.6f},{w:.6f}\n")
        bx, by = snapshot.ball_position
        bvx, bvy = snapshot.ball_velocity
        rows.append(f"{t},{BALL_ID},{bx:.6f},{by:.6f},0.000000,{bvx:.6f},{bvy:.6f},0.000000\n")
        f.writelines(rows)

    def on_end(self, match: Match, result: MatchResult) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
