"""Who goes to the ball: the robot that reaches it first (paper Section 2), judged by the
planner's travel time to the intercept point of the moving ball, not only by distance, and held
with hysteresis so the choice does not flicker. Seconds, metres, team frame.

After a restart the referee has placed every robot, and the view shows where they were before
for the camera's latency (``vision.latency_frames`` ticks): the choice is made afresh, without
hysteresis, on every tick until the view shows the placement. (Chosen once at the restart from
the stale view and then held, the attacker was the robot placed in its own half and the penalty
taker behind the ball went to wait for a pass: 13 penalty kicks in a row, not one taken.)
"""

from __future__ import annotations

import math

from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strike import meeting
from mirosot_sim.strike.model import contact_offset, predict_ball

#: Share of a straight distance that a sampled path's arc length may fall short by (Simpson's
#: rule on a coarse grid), for the lower bound of :func:`earliest_arrival`.
ARC_SLACK = 1e-3


class ArrivalSelector:
    """Picks the attacker every ``period_ticks`` ticks; keeps it unless another robot would
    arrive ``hysteresis_s`` earlier."""

    def __init__(self, hysteresis_s: float = 0.25, period_ticks: int = 15) -> None:
        self.hysteresis_s = hysteresis_s
        self.period_ticks = max(1, period_ticks)
        self.current: str | None = None
        self.tau_s = 0.0  # the current attacker's predicted time to the ball
        self._ticks = 0
        self._tau: dict[str, float] = {}  # each candidate's last time to the ball (warm start)
        self._afresh = 0  # ticks left on which the choice is made afresh (after a restart)

    def select(
        self, view: TeamView, candidates: tuple[RobotView, ...]
    ) -> tuple[str, tuple[float, float]]:
        """The attacker's id and the intercept point it should strike the ball at."""
        ids = [r.id for r in candidates]
        if view.restart is not None:  # placed: the view is stale for the camera's latency
            self._afresh = view.config.vision.latency_frames + 1
            self._tau.clear()
        afresh = self._afresh > 0
        self._afresh -= afresh
        due = self._ticks % self.period_ticks == 0 or self.current not in ids
        self._ticks += 1
        if due or afresh:
            times: dict[str, tuple[float, tuple[float, float]]] = {}
            current = self.current if self.current in ids and not afresh else None
            for r in sorted(candidates, key=lambda r: r.id != current):  # the current first
                if current is not None and r.id != current:
                    bar = times[current][0] - self.hysteresis_s
                    if earliest_arrival(view, r) >= bar:  # it cannot take over: no need
                        self._tau.pop(r.id, None)  # to time its plan (nor a stale guess)
                        continue
                times[r.id] = intercept(view, r, self._tau.get(r.id, 0.0))
            self._tau.update((k, v[0]) for k, v in times.items())
            best = min(times, key=lambda k: times[k][0])
            if current is None or times[best][0] < times[current][0] - self.hysteresis_s:
                self.current = best
            assert self.current is not None
            self.tau_s = times[self.current][0]
            return self.current, times[self.current][1]
        assert self.current is not None
        # between evaluations the intercept moves with the ball, at the last time estimate
        self.tau_s = max(0.0, self.tau_s - 1.0 / view.config.physics.camera_rate_hz)
        return self.current, predict_ball(view.ball, self.tau_s, view.config, view.field)


def earliest_arrival(view: TeamView, robot: RobotView) -> float:
    """A lower bound (s) of what :func:`intercept` can give ``robot``: the straight-line
    distance to the nearest contact point the ball can reach within the intercept horizon,
    run from the robot's speed at a_tMax up to vmax (no plan is shorter, no profile faster:
    Eqs. 13, 14, 19 only take speed away)."""
    ball, cfg, f = view.ball, view.config, view.field
    speed = ball.speed
    decel = cfg.ball.rolling_friction * cfg.physics.gravity_mps2
    reach = speed * meeting.INTERCEPT_HORIZON_S
    if decel > 0.0:
        reach = min(reach, speed * speed / (2.0 * decel))
    # predict_ball keeps its points a ball radius inside the walls: one estimated beyond that
    # (in a goal) may be brought nearer by as much as it is outside
    margin = cfg.ball.diameter_m / 2.0
    outside = math.hypot(
        max(abs(ball.x) - f.half_length + margin, 0.0),
        max(abs(ball.y) - f.half_width + margin, 0.0),
    )
    gap = math.hypot(ball.x - robot.x, ball.y - robot.y) - reach - outside
    distance = max(gap - contact_offset(cfg, view.field), 0.0) * (1.0 - ARC_SLACK)
    vmax, a = cfg.planner.vmax_mps, cfg.planner.at_max_mps2
    v0 = min(max(robot.speed, 0.0), vmax)
    run_up = (vmax * vmax - v0 * v0) / (2.0 * a)  # distance to reach vmax
    if distance <= run_up:
        return (math.sqrt(v0 * v0 + 2.0 * a * distance) - v0) / a
    return (vmax - v0) / a + (distance - run_up) / vmax


def intercept(
    view: TeamView, robot: RobotView, tau_guess: float = 0.0
) -> tuple[float, tuple[float, float]]:
    """Time (s) for ``robot`` to meet the ball of ``view``, and where
    (:func:`mirosot_sim.strike.meeting.intercept`, towards the opponents' goal)."""
    return meeting.intercept(view.ball, robot, view.config, view.field, tau_guess)
