"""What each team sees: the estimator's estimate turned into a :class:`TeamView` per team, in
the team's own frame (own goal at -x; field frame, SI units).

Both teams read the same estimate. The rows of a frame (every robot as a :class:`RobotView` and
the ball) are built once per estimate, on first use: both frames in one pass when both teams'
strategies read a view, else only the frame asked for (an external team's view is built only to
aim its ``HitBall``). :func:`new_team_view` is a cheaper ``TeamView(...)``, used only while it
makes what the constructor makes (:data:`team_view`; tests/match/test_lazy_views.py pins it).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import fields
from typing import NamedTuple

import numpy as np

from mirosot_sim.config import Config
from mirosot_sim.field import Field
from mirosot_sim.geometry import TAU
from mirosot_sim.physics.snapshot import FloatArray
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.teams import AWAY, HOME, team_of
from mirosot_sim.vision import Estimate
from mirosot_sim.vision.camera import frozen
from mirosot_sim.vision.estimate import mirrored_ball

TEAMS = (HOME, AWAY)


class ViewRows(NamedTuple):
    """One frame's robots of each team (in ``robot_ids`` order) and ball, for the views."""

    home: tuple[RobotView, ...]  # the home team's robots
    away: tuple[RobotView, ...]  # the away team's
    ball_position: np.ndarray  # (2,) m, read-only
    ball_velocity: np.ndarray  # (2,) m/s, read-only


class ViewBuilder:
    """The teams' views of one match's estimates; :meth:`see` each new estimate.

    ``both_frames``: build both frames' rows at once (both teams' strategies read a view every
    tick); else each frame only when asked for. ``poses`` and ``velocities``: the estimate's
    robot rows as floats (``robot_ids`` order), which the pilots and obstacles read too.
    """

    def __init__(
        self, field: Field, config: Config, robot_ids: Sequence[str], both_frames: bool
    ) -> None:
        self.field, self.config = field, config
        self.is_home = [team_of(rid) == HOME for rid in robot_ids]
        self.frames = TEAMS if both_frames else None
        self.estimate: Estimate | None = None
        self.poses: list[list[float]] = []
        self.velocities: list[list[float]] = []
        self.rows_of: dict[str, ViewRows] = {}

    def see(self, estimate: Estimate) -> None:
        """The estimate the views are built from, until the next one."""
        self.estimate = estimate
        # the estimate's robot rows as floats, once: views, obstacles and pilots all read them
        self.poses = estimate.robot_pose.tolist()
        self.velocities = estimate.robot_velocity.tolist()
        self.rows_of = {}  # its views' rows by frame, built on first use

    def rows(self, frame: str) -> ViewRows:
        """The estimate's robots and ball in ``frame`` (``home``: the field frame; ``away``: the
        field rotated by pi about the centre, as in ``Estimate.for_team``), split by team."""
        rows = self.rows_of.get(frame)
        if rows is None:
            self.rows_of.update(self.build_rows(self.frames or (frame,)))
            rows = self.rows_of[frame]
        return rows

    def build_rows(self, frames: tuple[str, ...]) -> dict[str, ViewRows]:
        """The rows of ``frames``, in one pass over the estimate's robots."""
        est = self.estimate
        assert est is not None, "see() an estimate first"
        new = tuple.__new__  # RobotView(...) without its Python __new__
        in_home, in_away = HOME in frames, AWAY in frames
        pi, tau = math.pi, TAU
        home_h: list[RobotView] = []  # home robots in the home frame, ...
        away_h: list[RobotView] = []
        home_a: list[RobotView] = []
        away_a: list[RobotView] = []
        for rid, (x, y, theta), (vx, vy, omega), is_home in zip(
            est.robot_ids, self.poses, self.velocities, self.is_home, strict=True
        ):
            if in_home:
                (home_h if is_home else away_h).append(
                    new(RobotView, (rid, x, y, theta, vx, vy, omega))
                )
            if in_away:
                # mirrored_robot(rid, x, y, theta, vx, vy, omega) written out, wrap_angle too
                # (the same operations in the same order; test_lazy_views pins them equal)
                (home_a if is_home else away_a).append(
                    new(RobotView, (rid, -x, -y, (theta + pi + pi) % tau - pi, -vx, -vy, omega))
                )
        position, velocity = est.ball_position, est.ball_velocity  # read-only as a rule
        if position.flags.writeable or velocity.flags.writeable:
            position, velocity = frozen(position.copy()), frozen(velocity.copy())
        out: dict[str, ViewRows] = {}
        if in_home:
            out[HOME] = ViewRows(tuple(home_h), tuple(away_h), position, velocity)
        if in_away:
            out[AWAY] = ViewRows(tuple(home_a), tuple(away_a), *mirrored_ball(position, velocity))
        return out

    def view(
        self, team: str, frame: str, goals: Callable[[str], int], restart: str | None
    ) -> TeamView:
        """``team``'s view in ``frame``: ``goals(team)`` its score, ``restart`` the referee's
        last restart this tick."""
        est = self.estimate
        assert est is not None, "see() an estimate first"
        rows = self.rows(frame)
        if team == HOME:
            own, opponents, other = rows.home, rows.away, AWAY
        else:
            own, opponents, other = rows.away, rows.home, HOME
        return team_view(  # positional, in field order
            est.t_s,
            team,
            own,
            opponents,
            rows.ball_position,
            rows.ball_velocity,
            self.field,
            self.config,
            goals(team),
            goals(other),
            restart,
        )


def new_team_view(
    t_s: float,
    team: str,
    own: tuple[RobotView, ...],
    opponents: tuple[RobotView, ...],
    ball_position: FloatArray,
    ball_velocity: FloatArray,
    field: Field,
    config: Config,
    score_own: int,
    score_opponent: int,
    restart: str | None,
) -> TeamView:
    """``TeamView(...)`` without its frozen dataclass ``__init__``, which sets each of the 11
    fields with its own ``object.__setattr__`` call (about 12,000 instructions more per view, 1 %
    of a tick): a new instance whose ``__dict__`` gets the fields, which is all that ``__init__``
    does. Used only while these parameters are TeamView's fields, in order (:data:`team_view`)."""
    view = object.__new__(TeamView)
    view.__dict__.update(
        t_s=t_s,
        team=team,
        own=own,
        opponents=opponents,
        ball_position=ball_position,
        ball_velocity=ball_velocity,
        field=field,
        config=config,
        score_own=score_own,
        score_opponent=score_opponent,
        restart=restart,
    )
    return view


def team_view_maker() -> Callable[..., TeamView]:
    """:func:`new_team_view` while it makes what ``TeamView(...)`` makes (the same fields in the
    same order, no ``__post_init__``, no slots), else TeamView itself."""
    names = tuple(f.name for f in fields(TeamView))
    params = new_team_view.__code__.co_varnames[: new_team_view.__code__.co_argcount]
    if names != params or hasattr(TeamView, "__post_init__") or "__slots__" in vars(TeamView):
        return TeamView
    return new_team_view


team_view = team_view_maker()
