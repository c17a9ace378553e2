"""The speeds a built-in team asks for, scaled to the robot of the match's config (m/s).

The built-in teams' speeds (the default team's ram and unstick pushes, its hit and near-area
speeds, the naive strikers' hit speed) are tuned on the MiroSot default robot, whose top speed is
:data:`REFERENCE_TOP_SPEED_MPS`. On another robot each is asked for as the same share of that
robot's top speed: multiplied by ``top / REFERENCE_TOP_SPEED_MPS``, where ``top`` is the lower of
the wheel speed loop's limit (``robot.max_wheel_speed_mps``) and the motor's no-load surface speed
(``motor.no_load_speed_rad_s * robot.wheel_radius_m``). A ball speed scales the same way: the
ball speed a hit gives is proportional to the robot's speed at contact. Every scaled speed is
then kept within the match's :class:`~mirosot_sim.strategy.commands.CommandLimits`.

Not scaled: the line-up approach of a hit (``actions.APPROACH_SPEED_MPS``, shared with the
pilot's ``HitBall``) and the default team's cap near its own goal area, both below every
shipped robot's limit; a hit's speed at contact is clamped to the planner's ``vmax_mps``.

With the default config ``top`` is 2.5 m/s, the factor is exactly 1.0 and every speed is the
same float as before (the default team's digests do not change).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from mirosot_sim.strategy.commands import CommandLimits, WheelSpeeds

if TYPE_CHECKING:
    from mirosot_sim.config import Config

REFERENCE_TOP_SPEED_MPS = 2.5
"""The top speed of the robot the built-in teams' speeds are tuned on (configs/default.yaml)."""


def top_speed(config: Config) -> float:
    """The robot's top surface speed (m/s): its wheel loop's limit or its motor's no-load
    speed, whichever is lower."""
    robot = config.robot
    return min(robot.max_wheel_speed_mps, config.motor.no_load_speed_rad_s * robot.wheel_radius_m)


@dataclass(frozen=True, slots=True)
class TeamSpeeds:
    """The scale of one config's robot and the limits its commands are checked against."""

    scale: float  # top_speed / REFERENCE_TOP_SPEED_MPS
    wheel_mps: float  # |a wheel set-point|, a cruising or arrival speed
    ball_mps: float  # a hit's ball speed

    @classmethod
    def of(cls, config: Config) -> TeamSpeeds:
        limits = CommandLimits.of(config)
        return cls(
            top_speed(config) / REFERENCE_TOP_SPEED_MPS, limits.wheel_mps, limits.ball_speed_mps
        )

    def drive(self, speed: float) -> float:
        """A robot speed tuned on the reference robot, for this one."""
        return min(speed * self.scale, self.wheel_mps)

    def ball(self, speed: float) -> float:
        """A ball speed tuned on the reference robot, for this one."""
        return min(speed * self.scale, self.ball_mps)

    def wheels(self, left: float, right: float) -> WheelSpeeds:
        """Wheel set-points (already scaled) kept within the wheels' limit."""
        w = self.wheel_mps
        return WheelSpeeds(min(max(left, -w), w), min(max(right, -w), w))


class SpeedsOf:
    """One team's :class:`TeamSpeeds` for the config of the views it is given (worked out
    again only when the config changes: one per match)."""

    __slots__ = ("_config", "_speeds")

    def __init__(self) -> None:
        self._config: Config | None = None
        self._speeds: TeamSpeeds | None = None

    def __call__(self, config: Config) -> TeamSpeeds:
        if self._speeds is None or config is not self._config:
            self._config, self._speeds = config, TeamSpeeds.of(config)
        return self._speeds
