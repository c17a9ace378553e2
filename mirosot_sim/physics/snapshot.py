"""A snapshot of the ground truth after a physics step, as plain numpy arrays (SI units).

Everything outside the physics layer (referee, vision, observers) reads snapshots, never pymunk.
Robots are indexed in the fixed order of :func:`mirosot_sim.teams.robot_ids` (home1..homeN,
away1..awayN), or the subset of it that a world was built with.
:meth:`mirosot_sim.physics.World.snapshot` makes a new one after each step it is asked for, with
read-only arrays that nothing else shares. This module imports no pymunk: vision and the referee
read snapshots without loading the physics engine.

:data:`new_snapshot` is the cheaper positional constructor the world builds its snapshots with
(:func:`~mirosot_sim.records.record_maker`, as the camera's detections and the estimates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from mirosot_sim.records import record_maker

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class Snapshot:
    """The truth at simulated time ``t_s``.

    robot_pose: (N, 3) x, y (m), theta (rad, counter-clockwise from +x), N = len(robot_ids)
    robot_velocity: (N, 3) vx, vy (m/s, field frame), omega (rad/s)
    wheel_speed: (N, 2) left, right wheel surface speed (m/s)
    wheel_slip: (N, 2, 2) per wheel [left, right]: longitudinal and lateral slip velocity of the
        contact point relative to the wheel's surface velocity, in the robot's frame (m/s;
        longitudinal along the heading, lateral to the robot's left)
    wheel_force_xy: (N, 2, 2) per wheel [left, right]: the ground's force on the robot at the
        wheel in the last physics step, in the field frame [x, y] (N); :attr:`wheel_force` is
        the same in the robot's frame
    ball_position: (2,) m; ball_velocity: (2,) m/s
    last_touch: the robot whose body touched the ball last (None: none yet)
    robot_collisions: robot-robot contacts begun since the world was built (a push that goes on
        counts once)
    """

    t_s: float
    robot_ids: tuple[str, ...]
    robot_pose: FloatArray
    robot_velocity: FloatArray
    wheel_speed: FloatArray
    wheel_slip: FloatArray
    wheel_force_xy: FloatArray
    ball_position: FloatArray
    ball_velocity: FloatArray
    last_touch: str | None = None
    robot_collisions: int = 0

    @property
    def wheel_force(self) -> FloatArray:
        """(N, 2, 2) per wheel [left, right]: the ground's force on the robot at the wheel in the
        last physics step, in the robot's frame [longitudinal, lateral] (N), as ``wheel_slip``.
        Coulomb: ``dot(wheel_force, wheel_slip) <= 0``, and ``|wheel_force| <= mu m g / 2``
        (equal while the wheel slips)."""
        return robot_frame(self.wheel_force_xy, self.robot_pose[:, 2])

    def index(self, robot_id: str) -> int:
        return self.robot_ids.index(robot_id)


def robot_frame(vectors_xy: FloatArray, theta: FloatArray) -> FloatArray:
    """Per-wheel vectors (N, 2, 2) [left, right] x [x, y] in the field frame turned into each
    robot's frame [along the heading ``theta`` (N,), to its left]."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    x, y = vectors_xy[:, :, 0], vectors_xy[:, :, 1]
    return np.stack([x * c + y * s, y * c - x * s], axis=-1)


#: ``Snapshot(...)`` with every field given positionally, without the frozen ``__init__`` (the
#: world's snapshots, at every tick).
new_snapshot = record_maker(Snapshot)
