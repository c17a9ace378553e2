"""The physics world: a pymunk Space with the field's walls, up to six robots and the ball (SI).

Built in a fixed order (walls in the boundary's order, robots in snapshot order, the ball,
the wheel probes, the joints), stepped with a fixed ``dt = 1 / physics_rate_hz`` on one thread,
and commanded only through this class's methods: same config and same commands give
bit-identical snapshots. Nothing here reads a clock or a random generator.

One substep (:meth:`World.step`): the speed loops and wheel targets write the wheel probes' rows
of the *state buffer* (every body's ``[angle, x, y, vx, vy, omega]`` in one numpy array, this
world's slot of its :class:`~mirosot_sim.physics.batch.WorldBatch`'s buffer, see
:mod:`~mirosot_sim.physics.bodyio`), the buffer is written into pymunk in one call, the space
steps ``dt``, the buffer is read back in one call, the wheels integrate the ground forces the
solver applied, and the ball's friction mode is advanced. A world built alone is a batch of one;
in a batch, the numpy calls serve all its worlds at once (see there). Python touches pymunk only
in those three calls; the rest is numpy on small arrays and a few plain floats (about 15
microseconds a substep for six robots, see ``mirosot-sim bench physics``). A placement writes
the buffer too, so the next write carries it into pymunk; a body's attributes must never be set
directly, or the next write would undo it.

Contacts: walls, robots and ball carry collision types :data:`WALL`, :data:`ROBOT`,
:data:`BALL`. Elasticity and friction are per shape and multiply: walls and robots both get the
square roots of ``robot.body_restitution`` and ``robot.body_friction`` (so robot-wall and
robot-robot contacts get those), and the ball gets ``ball.wall_restitution`` and
``ball.surface_friction`` divided by them (so ball-wall and ball-robot contacts get those). A
ball contact's restitution is set to ``ball.wall_restitution`` or ``ball.robot_restitution``
when it begins, which is when the bounce is computed. (With ``robot.body_friction = 0`` the ball
has no friction with walls and robots either: products cannot say otherwise.)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NoReturn

import numpy as np
import numpy.typing as npt
import pymunk
import pymunk.batch as pb

from mirosot_sim.config.schema import Config
from mirosot_sim.field import Field
from mirosot_sim.physics.ball import Ball
from mirosot_sim.physics.bodyio import BodyIO, space_advancer, space_stepper
from mirosot_sim.physics.robot import RobotFleet
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.physics.walls import wall_polygons
from mirosot_sim.teams import HOME, in_order, parse_robot_id
from mirosot_sim.teams import robot_ids as all_robot_ids

if TYPE_CHECKING:
    from mirosot_sim.physics.batch import WorldBatch

FloatArray = npt.NDArray[np.float64]

#: Collision types of the shapes.
WALL, ROBOT, BALL = 1, 2, 3

#: Overlap (m) pymunk leaves uncorrected between touching shapes (its default, 0.1, is in its
#: own units: 10 cm here). Half a millimetre keeps contacts steady and invisible.
COLLISION_SLOP_M = 0.0005

#: Fraction of an overlap between shapes that pymunk's position correction removes per step
#: (pymunk's default is 10% per 1/60 s, which at 240 Hz leaves half of an impact's overlap
#: after 0.1 s). 20% per step: a 4 mm overlap of a robot hitting a wall at 1.2 m/s is gone
#: (below 0.1 mm) after 17 steps, 0.07 s.
OVERLAP_CORRECTION_PER_STEP = 0.2

#: Where home's robots 1 to 3 start before anything places them (x, y in m), facing +x;
#: robots 4 to 11 stand in two columns of four (START_COLUMNS_X by START_ROWS_Y). Away's are
#: turned by 180 degrees about the centre spot.
_START = ((-0.60, 0.0), (-0.30, 0.25), (-0.30, -0.25))
START_COLUMNS_X = (-0.12, -0.42)
START_ROWS_Y = (-0.45, -0.15, 0.15, 0.45)


def start_pose(rid: str) -> tuple[float, float, float]:
    """Where robot ``rid`` starts before anything places it: (x, y, heading)."""
    team, number = parse_robot_id(rid) or (HOME, 1)
    if number <= len(_START):
        x, y = _START[number - 1]
    else:
        k = number - len(_START) - 1
        x, y = START_COLUMNS_X[k // 4 % 2], START_ROWS_Y[k % 4]
    return (x, y, 0.0) if team == HOME else (-x, -y, math.pi)


class NonFiniteError(ValueError):
    """A set-point or a placement that is not a finite number (the world's second wall: the
    match checks every command where it enters)."""


def check_robot_ids(config: Config, robot_ids: Sequence[str] | None) -> tuple[str, ...]:
    """``robot_ids`` (all of ``config.robots_per_team``'s when None) in snapshot order; a
    ValueError unless they are distinct robots of those teams."""
    valid = all_robot_ids(config.robots_per_team)
    if robot_ids is None:
        robot_ids = valid
    unknown = [r for r in robot_ids if r not in valid]
    if unknown or len(set(robot_ids)) != len(robot_ids):
        raise ValueError(
            f"robot ids must be distinct names from {', '.join(valid)}, got {robot_ids}"
        )
    return in_order(robot_ids)


class World:
    """The truth of a match: bodies, contacts and the clock, advanced one physics step at a time.

    ``robot_ids`` (robots of teams of ``config.robots_per_team``; all of them when not given)
    names the robots, kept in snapshot order (:func:`mirosot_sim.teams.in_order`); arrays of
    commands and snapshot rows follow that order.

    A world is a slot of a :class:`~mirosot_sim.physics.batch.WorldBatch`: built alone, of a
    batch of one. Its state rows and wheels live in the batch's arrays; its :meth:`step`,
    :meth:`step_tick` and :meth:`snapshot` act on its slot alone.
    """

    def __init__(self, config: Config, robot_ids: Sequence[str] | None = None) -> None:
        from mirosot_sim.physics.batch import WorldBatch

        WorldBatch(config, robot_ids, 1, first=self)

    def _build(self, batch: WorldBatch, slot: int) -> None:
        """Build this world's space into slot ``slot`` of ``batch`` (see the module's docstring
        for the order), its wheels at rest and its bodies at their start poses."""
        config = batch.config
        self._batch, self._slot = batch, slot
        self._solo: tuple[int, ...] | None = None if batch.size == 1 else (slot,)
        self.config = config
        self.field = Field(config.field)
        self.robot_ids: tuple[str, ...] = batch.robot_ids
        self._index = {rid: i for i, rid in enumerate(self.robot_ids)}
        self.substeps = config.physics.substeps
        self.dt = config.physics.physics_dt_s
        self._rate = config.physics.physics_rate_hz
        self.steps = 0  # physics steps taken
        self.robot_collisions = 0  # robot-robot contacts begun
        self.last_touch: str | None = None  # the last robot whose body touched the ball

        space = pymunk.Space()
        space.iterations = config.physics.solver_iterations
        space.gravity = (0.0, 0.0)
        space.collision_slop = COLLISION_SLOP_M
        space.collision_bias = (1.0 - OVERLAP_CORRECTION_PER_STEP) ** config.physics.physics_rate_hz
        self.space = space

        rc, bc = config.robot, config.ball
        e_body = math.sqrt(rc.body_restitution)
        u_body = math.sqrt(rc.body_friction)
        static = space.static_body
        for poly in wall_polygons(self.field):
            wall = pymunk.Poly(static, [tuple(p) for p in poly.tolist()])
            wall.collision_type = WALL
            wall.elasticity = e_body
            wall.friction = u_body
            space.add(wall)

        n = len(self.robot_ids)
        batch.wheels.clear(slot)
        self.robots = RobotFleet(config, n, static, batch.wheels, slot)
        self._shape_robot: dict[pymunk.Shape, str] = {}
        for rid, body, shape in zip(
            self.robot_ids, self.robots.bodies, self.robots.shapes, strict=True
        ):
            shape.collision_type = ROBOT
            shape.elasticity = e_body
            shape.friction = u_body
            self._shape_robot[shape] = rid
            space.add(body, shape)

        self.ball = Ball(config, static)
        ball_shape = self.ball.shape
        ball_shape.collision_type = BALL
        ball_shape.elasticity = bc.wall_restitution / e_body if e_body > 0.0 else 0.0
        ball_shape.friction = bc.surface_friction / u_body if u_body > 0.0 else 0.0
        space.add(self.ball.body, ball_shape)

        for probe in self.robots.probes:
            space.add(probe)
        for friction in self.robots.frictions:
            space.add(friction)
        for joint in self.robots.joints:
            space.add(joint)
        space.add(self.ball.friction)

        space.on_collision(ROBOT, ROBOT, begin=self._robot_robot_begin)
        space.on_collision(BALL, ROBOT, begin=self._ball_robot_begin, separate=self._ball_separate)
        space.on_collision(BALL, WALL, begin=self._ball_wall_begin, separate=self._ball_separate)
        self._robot_restitution = bc.robot_restitution
        self._wall_restitution = bc.wall_restitution

        # The state rows: the batch's buffer at this slot, read after and written before a step.
        self._state = batch.state[slot]
        self._io = BodyIO(space, self._state)
        self._check_order()
        self._ball_row = self._state[n]
        self._count = n
        self.ball.bind(self._ball_row)
        self._half_length = self.field.half_length
        self._space_step = space_stepper(self._io)
        self._move = space_advancer(self._io, self._space_step)
        self._pair = (slot, self.ball, self._ball_row, self.field)
        for rid in self.robot_ids:
            self.place_robot(rid, *start_pose(rid))
        self.place_ball(0.0, 0.0)

    def _check_order(self) -> None:
        """The state rows are robots, ball, probes, static body (pymunk's own order)."""
        ids = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, ids)
        got = list(memoryview(ids.int_buf()).cast("P"))
        bodies = [*self.robots.bodies, self.ball.body, *self.robots.probes, self.space.static_body]
        if got != [b.id for b in bodies]:
            raise RuntimeError("pymunk iterates the bodies in an unexpected order")

    @property
    def _pre_step(self) -> Callable[[], None]:
        """The batch's wheel model before pymunk's step (a hook for tests)."""
        return self._batch._pre_step

    @_pre_step.setter
    def _pre_step(self, value: Callable[[], None]) -> None:
        self._batch._pre_step = value

    @property
    def _post_step(self) -> Callable[[], None]:
        """The batch's wheel model after pymunk's step (a hook for tests)."""
        return self._batch._post_step

    @_post_step.setter
    def _post_step(self, value: Callable[[], None]) -> None:
        self._batch._post_step = value

    # --- collision callbacks ---------------------------------------------------------------------
    def _robot_robot_begin(
        self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object
    ) -> None:
        self.robot_collisions += 1

    def _ball_robot_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        arbiter.restitution = self._robot_restitution
        self.last_touch = self._shape_robot[arbiter.shapes[1]]
        self.ball.touched = True
        self.ball.contacts += 1

    def _ball_wall_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        arbiter.restitution = self._wall_restitution
        self.ball.touched = True
        self.ball.contacts += 1

    def _ball_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self.ball.contacts -= 1

    # --- commands --------------------------------------------------------------------------------
    def set_wheel_targets(self, targets: npt.ArrayLike) -> None:
        """Wheel speed set-points (N, 2) [left, right] in m/s for the speed loops; a set-point
        that is not finite is refused (:class:`NonFiniteError`): no NaN reaches pymunk."""
        t = np.asarray(targets, dtype=np.float64)
        if not math.isfinite(np.add.reduce(t, axis=None)):  # one sum: NaN and inf show in it
            self._refuse(t, "wheel set-point")
        self.robots.set_wheel_targets(t)

    def set_wheel_target_lists(self, left: list[float], right: list[float]) -> None:
        """:meth:`set_wheel_targets` from the left and the right set-points (m/s) as lists of
        floats in robot order (the match loop's): their finiteness is checked with one Python
        sum (NaN and inf show in it), cheaper than numpy's on a dozen numbers, and the array is
        built in the speed loops' own layout (a row per side)."""
        targets = left + right
        if not math.isfinite(sum(targets)):
            self._refuse(np.array([left, right], dtype=np.float64).T, "wheel set-point")
        self.robots.set_wheel_target_rows(np.array(targets, dtype=np.float64).reshape(2, -1))

    def _refuse(self, rows: npt.NDArray[np.float64], what: str) -> NoReturn:
        """Raise the error naming the first robot whose ``what`` in ``rows`` is not finite."""
        flat = rows.reshape(len(self.robot_ids), -1) if rows.size else rows.reshape(0, 1)
        for rid, row in zip(self.robot_ids, flat.tolist(), strict=False):
            if not all(math.isfinite(v) for v in row):
                raise NonFiniteError(f"{what} of {rid} is not finite: {row}")
        raise NonFiniteError(f"{what}s are not finite (too large to add up): {rows.tolist()}")

    def set_motor_commands(self, commands: npt.ArrayLike) -> None:
        """Motor commands (N, 2) in [-1, 1], bypassing the speed loops until the next targets."""
        self.robots.set_motor_commands(commands)

    def place_robot(
        self,
        robot_id: str,
        x: float,
        y: float,
        theta: float,
        vx: float = 0.0,
        vy: float = 0.0,
        omega: float = 0.0,
    ) -> None:
        """Put a robot at a pose with a velocity; its wheels roll at the matching speeds (a
        value that is not finite is refused)."""
        if not all(math.isfinite(v) for v in (x, y, theta, vx, vy, omega)):
            raise NonFiniteError(
                f"placement of {robot_id} is not finite: {(x, y, theta, vx, vy, omega)}"
            )
        i = self._index[robot_id]
        self._state[i] = (theta, x, y, vx, vy, omega)
        left, right = self.robots.rolling_wheel_speeds(theta, vx, vy, omega)
        self.robots.set_wheel_speeds(i, left, right)

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Put the ball somewhere with a velocity (a moving ball slides as if just hit; a
        value that is not finite is refused)."""
        if not all(math.isfinite(v) for v in (x, y, vx, vy)):
            raise NonFiniteError(f"placement of the ball is not finite: {(x, y, vx, vy)}")
        self._ball_row[:] = (0.0, x, y, vx, vy, 0.0)
        self.ball.placed(vx, vy)

    def forget_touch(self) -> None:
        """Forget which robot touched the ball last (``last_touch`` is None until the next
        touch): the match's scripted hits ask whether their robot touched the ball since."""
        self.last_touch = None

    # --- stepping --------------------------------------------------------------------------------
    def step(self) -> int:
        """One physics substep of ``dt``: the goal side (+1/-1) the ball entered, else 0."""
        return self._advance(1)

    def step_tick(self) -> int:
        """One camera tick (``substeps`` steps): the goal side (+1/-1) entered first, else 0.

        The goal is latched at the first substep in which the ball is wholly inside a goal, so
        a fast ball cannot cross the line and bounce out between two ticks unnoticed.
        """
        return self._advance(self.substeps)

    def _advance(self, steps: int) -> int:
        """``steps`` physics substeps of this slot (see the module's docstring); the goal
        entered first."""
        return self._batch._advance(steps, self._solo)[self._slot]

    def add_substep_hook(self, hook: Callable[[], None]) -> None:
        """Call ``hook()`` after each of this world's physics substeps, the world as that
        substep left it (:meth:`WorldBatch.add_substep_hook`; ``bench strikes`` watches a
        contact with it)."""
        self._batch.add_substep_hook(self._slot, hook)

    @property
    def time_s(self) -> float:
        """Simulated time (s) since the world was built."""
        return self.steps / self._rate

    # --- observation -----------------------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """The truth now, as plain read-only arrays (a new copy each call)."""
        snapshot = self._batch._snapshots(self._solo)[self._slot]
        assert snapshot is not None
        return snapshot
