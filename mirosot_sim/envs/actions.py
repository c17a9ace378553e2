"""The three action levels: flat vectors in [-1, 1] turned into a team's commands.

Every level is a flat float32 vector, one block per controlled robot (in ``robot_ids`` order),
every entry in [-1, 1] (values outside are clipped), in the acting team's own frame (own goal at
-x), exactly like a strategy's ``decide()`` output:

- ``wheels`` (2 per robot): left, right wheel surface speed, as a fraction of the wheel limit
  ``robot.max_wheel_speed_mps``; carried out as :class:`WheelSpeeds` by the wheel speed loops.
- ``velocity`` (2 per robot): forward speed as a fraction of ``robot.max_wheel_speed_mps`` and
  turn rate as a fraction of :data:`TURN_RATE_SCALE_RAD_S`; shaped to what the friction allows
  in one tick (the tracking controller's traction shaping: a_tMax along, a_rMax across, the
  wheels' differential traction in yaw) and turned into wheel set-points with the curvature kept
  when a wheel would exceed its limit.
- ``command`` (4 per robot): target x as a fraction of the half length and y of the half width
  (both less half a robot, so the target is on the field), heading at arrival as a fraction of
  pi, arrival speed mapped from [-1, 1] to [0, planner.vmax_mps]; carried out as :class:`PlanTo`
  (the Bezier planner with its friction-ellipse velocity profile and the avoidance of the other
  robots and the walls, re-planned only when the target moves).

Units: m, m/s, rad, rad/s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from mirosot_sim.config import Config
from mirosot_sim.control.tracking import Traction, wheels_one, within_traction
from mirosot_sim.records import record_maker
from mirosot_sim.strategy.commands import Command, PlanTo, WheelSpeeds

ACTIONS = ("wheels", "velocity", "command")
#: Entries per robot of each level.
BLOCK = {"wheels": 2, "velocity": 2, "command": 4}
#: Entry names per robot, for docs and tests.
FIELDS = {
    "wheels": ("left", "right"),
    "velocity": ("forward", "turn"),
    "command": ("x", "y", "heading", "speed"),
}
#: The turn rate (rad/s) that a ``velocity`` turn entry of 1 asks for: two turns a second, about
#: what the traction allows a robot at rest to reach in a fifth of a second.
TURN_RATE_SCALE_RAD_S = 4.0 * math.pi
#: ``WheelSpeeds(...)`` without its frozen ``__init__`` (a ``wheels`` action's, every step).
_new_wheel_speeds = record_maker(WheelSpeeds)
#: The dtypes whose ``tolist`` gives the float64 values directly (numpy's own dtype objects).
_FLOATS = (np.dtype(np.float32), np.dtype(np.float64))


class VelocityShaper:
    """One robot's body speeds shaped tick to tick by the tracking controller's traction
    shaping (:func:`~mirosot_sim.control.tracking.within_traction`, as the pilot's), then its
    wheel set-points."""

    def __init__(self, robot_id: str, config: Config) -> None:
        self.robot_id = robot_id
        self.traction = Traction.of(config)
        self.track_m = config.robot.wheel_track_m
        self.max_wheel_mps = config.robot.max_wheel_speed_mps
        self.last_v = self.last_omega = 0.0  # what the robot was last asked for (m/s, rad/s)

    def reset(self) -> None:
        """At rest (a reset or a referee's placement)."""
        self.last_v = self.last_omega = 0.0

    def wheels(self, v_mps: float, omega_rad_s: float) -> WheelSpeeds:
        v, omega = within_traction(v_mps, omega_rad_s, self.last_v, self.last_omega, self.traction)
        left, right, self.last_v, self.last_omega = wheels_one(
            v, omega, self.track_m, self.max_wheel_mps
        )
        return WheelSpeeds(left, right)


class ActionCodec:
    """Turns one level's flat vector into commands for ``robots`` (one team's, in its frame)."""

    def __init__(self, level: str, config: Config, robots: Sequence[str]) -> None:
        if level not in ACTIONS:
            raise ValueError(f"action must be one of {', '.join(ACTIONS)}; got {level!r}")
        self.level = level
        self.robots = tuple(robots)
        self.block = BLOCK[level]
        self.size = self.block * len(self.robots)
        robot, f = config.robot, config.field
        self.wheel_mps = robot.max_wheel_speed_mps
        half = 0.5 * robot.size_m
        self.x_m = 0.5 * f.length_m - half
        self.y_m = 0.5 * f.width_m - half
        self.vmax = config.planner.vmax_mps
        self.shapers = {rid: VelocityShaper(rid, config) for rid in self.robots}

        #: ``velocity``: each robot's body speeds asked for (m/s, rad/s), re-shaped every tick
        self.targets: dict[str, tuple[float, float]] = {}

    def reset(self, forget: bool = True) -> None:
        """The robots at rest (an episode's start, a referee's placement); ``forget``: drop the
        velocity targets too (an episode's start)."""
        for shaper in self.shapers.values():
            shaper.reset()
        if forget:
            self.targets.clear()

    def hold(self, skip: Mapping[str, Command] | None = None) -> dict[str, Command]:
        """This tick's commands for the robots that keep their last action (all but ``skip``'s):
        a ``velocity`` target is shaped again every tick, as the tracking controller's would be;
        the other levels' commands simply stand (nothing to give)."""
        if not self.targets:
            return {}
        shapers = self.shapers
        return {
            rid: shapers[rid].wheels(v, omega)
            for rid, (v, omega) in self.targets.items()
            if skip is None or rid not in skip
        }

    def decode_wheels_rows(self, actions: npt.NDArray[np.float64]) -> list[dict[str, Command]]:
        """``wheels`` commands of many vectors at once: ``actions`` (k, size) float64, finite
        (the caller checked them), each row as :meth:`decode` would decode it (the same clip,
        the same products, in numpy over the whole array)."""
        speeds = np.clip(actions, -1.0, 1.0)
        speeds *= self.wheel_mps
        robots, new = self.robots, _new_wheel_speeds
        out: list[dict[str, Command]] = []
        for row in speeds.tolist():
            it = iter(row)
            out.append(dict(zip(robots, map(new, it, it), strict=True)))
        return out

    def decode(
        self, action: npt.ArrayLike, robots: Sequence[str] | None = None
    ) -> dict[str, Command]:
        """Commands from a vector of ``size`` entries (or of one block per robot of ``robots``,
        a subset in the same order)."""
        robots = self.robots if robots is None else robots
        if action.__class__ is np.ndarray and action.ndim == 1 and action.dtype in _FLOATS:
            raw = action.tolist()  # the usual action: a float vector; its floats exactly
        else:
            given = np.asarray(action)
            if given.dtype.kind not in "biuf":  # complex (its imaginary part), text, objects
                raise ValueError(
                    f"a {self.level} action must be real numbers, got dtype {given.dtype}"
                )
            raw = given.astype(np.float64).reshape(-1).tolist()
        if len(raw) != self.block * len(robots):
            raise ValueError(
                f"a {self.level} action has {self.block * len(robots)} entries, got {len(raw)}"
            )
        values = [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in raw]  # NaN: refused below
        total = sum(values)  # NaN if any entry is NaN (the clipped entries are finite)
        if total != total:
            raise ValueError(f"a {self.level} action has NaN entries")
        b = self.block
        out: dict[str, Command] = {}
        if self.level == "wheels":
            w = self.wheel_mps
            it = iter(values)
            for rid, left, right in zip(robots, it, it, strict=True):
                out[rid] = _new_wheel_speeds(left * w, right * w)
        elif self.level == "velocity":
            w, turn = self.wheel_mps, TURN_RATE_SCALE_RAD_S
            for k, rid in enumerate(robots):
                v, omega = values[b * k] * w, values[b * k + 1] * turn
                self.targets[rid] = (v, omega)
                out[rid] = self.shapers[rid].wheels(v, omega)
        else:
            for k, rid in enumerate(robots):
                x, y, heading, speed = values[b * k : b * k + 4]
                out[rid] = PlanTo(
                    x * self.x_m, y * self.y_m, heading * math.pi, 0.5 * (speed + 1.0) * self.vmax
                )
        return out
