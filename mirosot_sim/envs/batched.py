"""The vector env's observation and reward, computed once over a batch of B matches.

Each is the single env's computation (:class:`~mirosot_sim.envs.layout.FieldState` with
:meth:`~mirosot_sim.envs.layout.Layout.observe`, :class:`~mirosot_sim.envs.rewards.TeamReward`)
written over (B, ...) arrays with elementwise numpy ufuncs only, in the same order of operations,
so that every slot's numbers are the single env's to the bit (``tests/envs/test_vector.py`` pins
it). The one per-slot step is the distance of the shaping terms: ``math.hypot`` (correctly
rounded, and not always ``numpy.hypot``'s bits) over the batch's differences, as the single env
takes it; only the terms that are weighted are computed.

Units in: metres, m/s, rad, rad/s (field frame); observations dimensionless, rewards as the
terms say (:mod:`~mirosot_sim.envs.rewards`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from mirosot_sim.config import Config
from mirosot_sim.envs.layout import BALL_SIZE, Layout
from mirosot_sim.envs.rewards import TERMS
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.physics.robot import clip_function
from mirosot_sim.teams import team_of

FloatArray = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
BoolArray = npt.NDArray[np.bool_]
IndexArray = npt.NDArray[np.intp]
Rows = IndexArray | slice
#: Every row (a slot index is an array of rows, this the whole batch).
ALL = slice(None)
_ONE = np.array(1.0, dtype=np.float32)
_MINUS_ONE = np.array(-1.0, dtype=np.float32)
_clip = clip_function()


class FieldStateBatch:
    """B :class:`~mirosot_sim.envs.layout.FieldState` vectors as the rows of one (B, S) array,
    in the same entry order (ball x, y, vx, vy; robot poses; robot velocities; sin; cos)."""

    def __init__(self, size: int, n_robots: int) -> None:
        n = self.n_robots = n_robots
        self.vector = np.zeros((size, BALL_SIZE + 8 * n))
        self._velocity = slice(BALL_SIZE + 3 * n, BALL_SIZE + 6 * n)
        self._heading = slice(BALL_SIZE + 2, BALL_SIZE + 3 * n, 3)
        self._sin = slice(BALL_SIZE + 6 * n, BALL_SIZE + 7 * n)
        self._cos = slice(BALL_SIZE + 7 * n, BALL_SIZE + 8 * n)
        rotation = np.full(self.vector.shape[1], -1.0)
        rotation[BALL_SIZE + 2 : BALL_SIZE + 6 * n : 3] = 1.0
        self._factors = np.stack((np.ones_like(rotation), rotation))  # [not rotated, rotated]

    def fill(
        self,
        rows: Rows,
        ball_position: FloatArray,
        ball_velocity: FloatArray,
        robot_pose: FloatArray,
        robot_velocity: FloatArray,
        rotated: BoolArray | None = None,
    ) -> None:
        """Rows ``rows`` (``slice(None)``: all) from (k, 2), (k, 2), (k, N, 3) or (k, 3N),
        (k, N, 3) or (k, 3N) arrays; ``rotated``: (k,) which are in the away frame (turned back
        to the field frame as FieldState does)."""
        k = ball_position.shape[0]
        every = isinstance(rows, slice) and rows == slice(None)
        part = self.vector if every else np.empty((k, self.vector.shape[1]))
        pose, velocity = robot_pose.reshape(k, -1), robot_velocity.reshape(k, -1)
        np.concatenate(
            (ball_position, ball_velocity, pose, velocity),
            axis=1,
            out=part[:, : self._velocity.stop],
        )
        heading = part[:, self._heading]
        np.sin(heading, out=part[:, self._sin])
        np.cos(heading, out=part[:, self._cos])
        if rotated is not None and rotated.any():
            part *= self._factors[rotated.astype(np.intp)]
        if not every:
            self.vector[rows] = part


class LayoutBatch:
    """A :class:`~mirosot_sim.envs.layout.Layout` cut from every row of a
    :class:`FieldStateBatch` at once."""

    def __init__(self, layout: Layout) -> None:
        self.layout = layout
        self.index = layout.index
        self.size = layout.size
        self._home = layout.scale_home
        self._scales = np.stack((layout.scale_away, layout.scale_home))

    def observe(
        self, state: FieldStateBatch, frame_is_home: BoolArray, rows: Rows = ALL
    ) -> Float32Array:
        """The observations of ``rows`` (k, size), each ``layout.observe`` of that row's state
        in a frame that is the field frame where ``frame_is_home`` (k,) is true."""
        vector = state.vector
        raw = (vector if isinstance(rows, slice) else vector[rows]).take(self.index, axis=1)
        if rows is not ALL and isinstance(rows, slice) and rows != ALL:
            raw = raw[rows]
        scale = self._home if frame_is_home.all() else self._scales[frame_is_home.astype(np.intp)]
        out = np.empty(raw.shape, dtype=np.float32)
        # the float64 products rounded to float32 on the way out (raw.astype's bits)
        np.multiply(raw, scale, out=out, casting="same_kind")
        _clip(out, _MINUS_ONE, _ONE, out=out)
        return out


def hypot(dx: FloatArray, dy: FloatArray) -> FloatArray:
    """``math.hypot`` of each pair (the single env's distance, bit for bit)."""
    flat = [math.hypot(a, b) for a, b in zip(dx.ravel().tolist(), dy.ravel().tolist(), strict=True)]
    return np.array(flat, dtype=np.float64).reshape(dx.shape)


class RewardBatch:
    """One team's reward terms in each of B matches (:class:`~mirosot_sim.envs.rewards.TeamReward`
    over arrays): ``terms[k]`` is the (B,) array of term ``TERMS[k]``."""

    def __init__(
        self,
        team: str,
        config: Config,
        robot_ids: Sequence[str],
        weights: Mapping[str, float],
        size: int,
    ) -> None:
        self.team = team
        self._weighted = tuple((TERMS.index(name), w) for name, w in weights.items())
        self.rows = np.array(
            [i for i, rid in enumerate(robot_ids) if team_of(rid) == team], dtype=np.intp
        )
        self.half_length = 0.5 * config.field.length_m
        w = config.robot.max_wheel_speed_mps
        self.energy_scale = 0.5 / (w * w * config.physics.camera_rate_hz)  # per tick
        self.progress = "ball_progress" in weights
        self.approach = "ball_approach" in weights and bool(len(self.rows))
        self.energy = "energy" in weights
        self.terms = np.zeros((len(TERMS), size))
        self._ball_goal_m = np.zeros(size)
        self._nearest_m = np.zeros(size)
        self._goal = TERMS.index("goal")
        self._kinds = {
            EventKind.PENALTY: TERMS.index("penalties"),
            EventKind.GOAL_KICK: TERMS.index("goal_kicks"),
        }
        self._free_balls = TERMS.index("free_balls")

    @property
    def needs_truth(self) -> bool:
        """Whether a tick needs the snapshots' arrays (a shaping or energy term is weighted)."""
        return self.progress or self.approach or self.energy

    def begin_step(self, rows: Rows = slice(None)) -> None:
        self.terms[:, rows] = 0.0

    def start(
        self,
        rows: Rows,
        ball_position: FloatArray,
        robot_pose: FloatArray,
        frame_is_home: BoolArray,
    ) -> None:
        """The potentials of new states in ``rows`` (resets or placements): (k, 2), (k, N, 3),
        (k,)."""
        if self.progress:
            self._ball_goal_m[rows] = self._ball_to_goal(ball_position, frame_is_home)
        if self.approach:
            self._nearest_m[rows] = self._nearest(ball_position, robot_pose)

    def events(self, b: int, events: Sequence[Event]) -> None:
        """Slot ``b``'s events of a tick (goals, penalties, goal kicks, free balls)."""
        terms = self.terms
        for e in events:
            kind = e.kind
            if kind == EventKind.GOAL:
                terms[self._goal, b] += 1.0 if e.team == self.team else -1.0
            elif kind in self._kinds and e.team != self.team:
                terms[self._kinds[kind], b] -= 1.0
            elif kind == EventKind.FREE_BALL:
                terms[self._free_balls, b] -= 1.0

    def _shaped(
        self, term: str, last_m: FloatArray, rows: IndexArray, d: FloatArray, moved: BoolArray
    ) -> None:
        """A shaping term of the slots ``rows``: the distance ``d`` (m) fell by as much since
        the last tick (``last_m``, then set to ``d``), except where the referee placed."""
        terms, k = self.terms, TERMS.index(term)
        change = last_m[rows] - d
        terms[k, rows] = np.where(moved, terms[k, rows] + change, terms[k, rows])
        last_m[rows] = d

    def tick(
        self,
        rows: IndexArray,
        ball_position: FloatArray,
        robot_pose: FloatArray,
        wheel_speed: FloatArray,
        placed: BoolArray,
        frame_is_home: BoolArray,
    ) -> None:
        """One tick of the slots ``rows`` (k,): their truth (k, 2), (k, N, 3), (k, N, 2), which
        of them the referee placed (k,), their frames (k,). Events go through :meth:`events`."""
        terms = self.terms
        moved = ~placed
        if self.progress:
            d = self._ball_to_goal(ball_position, frame_is_home)
            self._shaped("ball_progress", self._ball_goal_m, rows, d, moved)
        if self.approach:
            d = self._nearest(ball_position, robot_pose)
            self._shaped("ball_approach", self._nearest_m, rows, d, moved)
        if self.energy:
            wheels = wheel_speed[:, self.rows, :]
            total = np.zeros(len(rows))
            for j in range(wheels.shape[1]):  # in robot order, as the single env sums them
                left, right = wheels[:, j, 0], wheels[:, j, 1]
                total += left * left + right * right
            k = TERMS.index("energy")
            terms[k, rows] -= total * self.energy_scale

    def reward(self) -> FloatArray:
        """Every slot's weighted sum, (B,) (``0.0 + w1 t1 + w2 t2 ...`` as the single env)."""
        if self.terms.shape[1] == 1:  # one slot: the same sum in Python floats (IEEE doubles)
            column = self.terms[:, 0].tolist()
            total = 0.0
            for k, w in self._weighted:
                total += w * column[k]
            return np.array([total])
        out = np.zeros(self.terms.shape[1])
        for k, w in self._weighted:
            out += w * self.terms[k]
        return out

    def _ball_to_goal(self, ball_position: FloatArray, frame_is_home: BoolArray) -> FloatArray:
        goal_x = np.where(frame_is_home, self.half_length, -self.half_length)  # the attacked goal
        return hypot(goal_x - ball_position[:, 0], ball_position[:, 1])

    def _nearest(self, ball_position: FloatArray, robot_pose: FloatArray) -> FloatArray:
        own = robot_pose[:, self.rows, :]
        dx = own[:, :, 0] - ball_position[:, 0:1]
        dy = own[:, :, 1] - ball_position[:, 1:2]
        return np.asarray(hypot(dx, dy).min(axis=1))
