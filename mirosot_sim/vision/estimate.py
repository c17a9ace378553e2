"""What both teams' strategies know of the world at a camera tick: the filtered estimate (SI units).

An :class:`Estimate` is in the field frame (``frame == "home"``: the home team's view is the field
frame) or in a team-relative frame. :meth:`Estimate.for_team` gives the away team the field rotated
by pi about the centre (``geometry.mirrored_robot`` for each robot, :func:`mirrored_ball`): the
match's views of the away frame use the same two functions (:mod:`mirosot_sim.match.views`).
Robot ids and their order never change, so ``index("away1")`` is the same row in every view.
Arrays are read-only: the same estimate is handed to both teams.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mirosot_sim.geometry import Pose, mirrored_robot
from mirosot_sim.physics.snapshot import FloatArray
from mirosot_sim.teams import AWAY, HOME, team_of
from mirosot_sim.vision.camera import BoolArray, frozen

TEAMS = (HOME, AWAY)


def mirrored_ball(position: FloatArray, velocity: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The ball's position (m) and velocity (m/s) seen from the other end of the field (both
    negated), as new read-only arrays."""
    return frozen(-position), frozen(-velocity)


@dataclass(frozen=True, slots=True)
class Estimate:
    """The estimated state at simulated time ``t_s``, compensated for the camera latency.

    robot_pose: (N, 3) x, y (m), heading (rad, in [-pi, pi)); rows in ``robot_ids`` order
    robot_velocity: (N, 3) vx, vy (m/s, in this estimate's frame), omega (rad/s)
    ball_position: (2,) m; ball_velocity: (2,) m/s
    robot_tracked: (N,) bool, False for a robot never seen or lost for longer than the estimator's
        coasting limit (its pose is then the last one held, or zeros if never seen, and its
        velocity zero)
    ball_tracked: the same for the ball
    frame: ``"home"`` (the field frame) or ``"away"`` (rotated by pi)
    """

    t_s: float
    robot_ids: tuple[str, ...]
    robot_pose: FloatArray
    robot_velocity: FloatArray
    ball_position: FloatArray
    ball_velocity: FloatArray
    robot_tracked: BoolArray = field(default_factory=lambda: frozen(np.ones(0, dtype=bool)))
    ball_tracked: bool = True
    frame: str = HOME

    def __post_init__(self) -> None:
        if self.robot_tracked.shape != (len(self.robot_ids),):
            object.__setattr__(
                self, "robot_tracked", frozen(np.ones(len(self.robot_ids), dtype=bool))
            )
        if self.frame not in TEAMS:
            raise ValueError(f"frame must be one of {TEAMS}, not {self.frame!r}")

    def for_team(self, team: str) -> Estimate:
        """This estimate as ``team`` sees it (``"home"``: the field frame; ``"away"``: rotated)."""
        if team not in TEAMS:
            raise ValueError(f"team must be one of {TEAMS}, not {team!r}")
        if team == self.frame:
            return self
        rows = [
            mirrored_robot(rid, x, y, theta, vx, vy, omega)
            for rid, (x, y, theta), (vx, vy, omega) in zip(
                self.robot_ids,
                self.robot_pose.tolist(),
                self.robot_velocity.tolist(),
                strict=True,
            )
        ]
        n = len(rows)
        pose = np.array([row[1:4] for row in rows], dtype=np.float64).reshape(n, 3)
        velocity = np.array([row[4:7] for row in rows], dtype=np.float64).reshape(n, 3)
        ball_position, ball_velocity = mirrored_ball(self.ball_position, self.ball_velocity)
        return Estimate(
            t_s=self.t_s,
            robot_ids=self.robot_ids,
            robot_pose=frozen(pose),
            robot_velocity=frozen(velocity),
            ball_position=ball_position,
            ball_velocity=ball_velocity,
            robot_tracked=self.robot_tracked,
            ball_tracked=self.ball_tracked,
            frame=team,
        )

    def index(self, robot_id: str) -> int:
        """The row of ``robot_id`` in the robot arrays."""
        return self.robot_ids.index(robot_id)

    def pose_of(self, robot_id: str) -> Pose:
        """The estimated pose of one robot (m, rad)."""
        x, y, theta = self.robot_pose[self.index(robot_id)]
        return Pose(float(x), float(y), float(theta))

    def velocity_of(self, robot_id: str) -> tuple[float, float, float]:
        """The estimated (vx, vy, omega) of one robot (m/s, m/s, rad/s)."""
        vx, vy, omega = self.robot_velocity[self.index(robot_id)]
        return float(vx), float(vy), float(omega)

    def indices_of(self, team: str) -> tuple[int, ...]:
        """Rows of ``team``'s robots (``"home"`` or ``"away"``: ids are never mirrored)."""
        return tuple(i for i, rid in enumerate(self.robot_ids) if team_of(rid) == team)
