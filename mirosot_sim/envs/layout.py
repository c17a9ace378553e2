"""The flat observation vector of one team (or one robot) and its scales, worked out once.

Layout (float32, every entry clipped to [-1, 1]), in the observing team's own frame (its own goal
at -x, whichever end it defends this half):

====================  =====  ==============================================================
block                 size   entries
====================  =====  ==============================================================
ball                  4      x, y, vx, vy
each own robot        7      x, y, sin(theta), cos(theta), vx, vy, omega
each opponent         7      the same
====================  =====  ==============================================================

Own robots come in ``robot_ids`` order (the Gymnasium env); a robot's own observation in the
PettingZoo env puts that robot first, then its team-mates, then the opponents. Scales: x by the
half length plus the goal depth (the ball can be inside a goal), y by the half width, robot
velocities by the wheel speed limit, turn rates by the wheel limit's spin rate
(2 v_wheel / track), ball velocities by :data:`BALL_SPEED_SCALE_MPS`. A robot the camera has lost
keeps its last estimate (see :class:`~mirosot_sim.vision.Estimate`).

Units in: metres, m/s, rad, rad/s (field frame); out: dimensionless.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mirosot_sim.config import Config
from mirosot_sim.physics.robot import clip_function
from mirosot_sim.teams import team_of

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]

BALL_SIZE = 4
ROBOT_SIZE = 7
#: The ball speed that maps to 1 (m/s): twice the default wheel limit, above any shot.
BALL_SPEED_SCALE_MPS = 5.0
#: Entries of a robot block and of the ball block, for docs and tests.
ROBOT_FIELDS = ("x", "y", "sin_theta", "cos_theta", "vx", "vy", "omega")
BALL_FIELDS = ("x", "y", "vx", "vy")
# The clip to [-1, 1] in one ufunc call, its bounds as 0-d float32 arrays (a ufunc takes them
# faster than Python floats).
_clip = clip_function()
_ONE = np.array(1.0, dtype=np.float32)
_MINUS_ONE = np.array(-1.0, dtype=np.float32)


class FieldState:
    """The state every observation is cut from, one flat float64 vector (field frame, unscaled),
    in the order its sources give it, so that a fill is four plain copies: the ball's x, y, vx,
    vy; each robot's x, y, theta (``robot_ids`` order); each robot's vx, vy, omega; each robot's
    sin(theta); each robot's cos(theta). :func:`robot_entries` says where a robot's block is.
    Filled in place each step: no allocation."""

    def __init__(self, n_robots: int) -> None:
        n = n_robots
        self.vector = v = np.zeros(BALL_SIZE + 8 * n)
        # views of its parts: an assignment to each is a copy without a temporary
        self._ball_position, self._ball_velocity = v[0:2], v[2:BALL_SIZE]
        self._robot_pose = v[BALL_SIZE : BALL_SIZE + 3 * n].reshape(n, 3)
        self._robot_velocity = v[BALL_SIZE + 3 * n : BALL_SIZE + 6 * n].reshape(n, 3)
        self._heading = v[BALL_SIZE + 2 : BALL_SIZE + 3 * n : 3]
        self._sin = v[BALL_SIZE + 6 * n : BALL_SIZE + 7 * n]
        self._cos = v[BALL_SIZE + 7 * n :]
        # the rotation by pi back to the field frame: all but headings and turn rates negated
        self._rotation = np.full(v.shape, -1.0)
        self._rotation[BALL_SIZE + 2 : BALL_SIZE + 6 * n : 3] = 1.0

    def fill(
        self,
        ball_position: FloatArray,
        ball_velocity: FloatArray,
        robot_pose: FloatArray,
        robot_velocity: FloatArray,
        rotated: bool = False,
    ) -> None:
        """From a snapshot's or an estimate's arrays; ``rotated``: they are in the away frame."""
        self._ball_position[...] = ball_position
        self._ball_velocity[...] = ball_velocity
        self._robot_pose[...] = robot_pose
        self._robot_velocity[...] = robot_velocity
        np.sin(self._heading, out=self._sin)
        np.cos(self._heading, out=self._cos)
        if rotated:  # back to the field frame: all but the turn rates change sign
            self.vector *= self._rotation


def robot_entries(n_robots: int, row: int) -> list[int]:
    """Where robot ``row``'s block (x, y, sin, cos, vx, vy, omega) is in a :class:`FieldState`
    of ``n_robots`` robots."""
    pose = BALL_SIZE + 3 * row
    velocity = BALL_SIZE + 3 * n_robots + 3 * row
    trig = BALL_SIZE + 6 * n_robots + row
    return [pose, pose + 1, trig, trig + n_robots, velocity, velocity + 1, velocity + 2]


@dataclass(frozen=True)
class Layout:
    """How one observer's vector is cut from a :class:`FieldState`.

    ``index``: the entries of the state vector in observation order; ``rows``: the robots
    (indices into ``robot_ids``) in that order; ``scale_home`` and ``scale_away``: the
    multipliers when the observer's frame is the field frame or the field rotated by pi (signs
    folded in: the rotation negates every entry but the turn rates)."""

    index: npt.NDArray[np.intp]
    rows: npt.NDArray[np.intp]
    scale_home: FloatArray
    scale_away: FloatArray

    @property
    def size(self) -> int:
        return int(self.scale_home.shape[0])

    def observe(self, state: FieldState, frame_is_home: bool) -> Float32Array:
        """The observation: a fresh float32 vector (the float64 products rounded, then clipped:
        rounding keeps the order and +-1 exactly, so the same as clipping first)."""
        raw = state.vector.take(self.index)
        raw *= self.scale_home if frame_is_home else self.scale_away
        out = raw.astype(np.float32)
        _clip(out, _MINUS_ONE, _ONE, out=out)
        return out


def scales(config: Config) -> tuple[FloatArray, FloatArray]:
    """The (4,) ball and (7,) robot block scales (1 / the value that maps to 1)."""
    f, robot = config.field, config.robot
    x_scale = 1.0 / (0.5 * f.length_m + f.goal_depth_m)
    y_scale = 1.0 / (0.5 * f.width_m)
    v_scale = 1.0 / robot.max_wheel_speed_mps
    omega_scale = robot.wheel_track_m / (2.0 * robot.max_wheel_speed_mps)
    b = 1.0 / BALL_SPEED_SCALE_MPS
    ball = np.array([x_scale, y_scale, b, b])
    rob = np.array([x_scale, y_scale, 1.0, 1.0, v_scale, v_scale, omega_scale])
    return ball, rob


def layout(config: Config, robot_ids: Sequence[str], team: str, first: str | None = None) -> Layout:
    """``team``'s layout over a world of ``robot_ids``; ``first``: a robot of ``team`` to put
    before its team-mates (a robot's own view)."""
    own = [i for i, rid in enumerate(robot_ids) if team_of(rid) == team]
    if first is not None:
        k = list(robot_ids).index(first)
        own = [k, *(i for i in own if i != k)]
    opponents = [i for i, rid in enumerate(robot_ids) if team_of(rid) != team]
    rows = np.array(own + opponents, dtype=np.intp)
    n = len(robot_ids)
    entries = list(range(BALL_SIZE))
    for r in rows.tolist():
        entries += robot_entries(n, r)
    index = np.array(entries, dtype=np.intp)
    ball, rob = scales(config)
    home = np.concatenate((ball, np.tile(rob, len(rows))))
    sign = np.concatenate((-np.ones(BALL_SIZE), np.tile(np.array([-1.0] * 6 + [1.0]), len(rows))))
    return Layout(index, rows, home, home * sign)


def labels(robot_ids: Sequence[str], rows: Sequence[int]) -> list[str]:
    """Names of the entries, e.g. ``ball.x`` ... ``home2.omega``: the documented layout."""
    out = [f"ball.{n}" for n in BALL_FIELDS]
    for i in rows:
        out += [f"{robot_ids[i]}.{n}" for n in ROBOT_FIELDS]
    return out
