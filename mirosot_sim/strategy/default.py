"""The built-in ``default`` team: a goalkeeper, an attacker chosen by earliest arrival and a
supporter that blocks or offers a pass (paper Section 2: the nearest robot goes to the ball,
an action selection gives the hit point, direction of hit and hit speed).

Roles each tick, in the team's own frame (own goal at -x):
- keeper (the team's first robot): on its goal line, following the ball's predicted crossing
  point, clearing the ball when it rests in the goal area;
- attacker: of the two field robots, the one that reaches the ball first by the planner's travel
  time to the intercept point, with hysteresis so the choice does not flicker; it shoots, passes,
  clears or dribbles;
- supporter: the other one, blocking between ball and own goal when the ball is in the own half,
  else waiting for a pass in the opponents' half, outside their goal area.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mirosot_sim.strategy import actions
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import Command, GoToPose, PlanTo
from mirosot_sim.strategy.selection import ArrivalSelector

#: Keeper stands this far in front of its goal line (m): half a robot plus a little.
KEEPER_LINE_OFFSET_M = 0.05
#: The keeper leaves its line to clear a ball slower than this inside its goal area (m/s).
KEEPER_CLEAR_SPEED_MPS = 0.4
#: Balls this close to the own goal area (m, beyond a robot's size) are left to the keeper.
KEEPER_BALL_MARGIN_M = 0.03
#: Field players keep their targets this many robot sizes outside the own goal area.
AREA_CLEARANCE = 1.25
#: The supporter's target keeps this many robot sizes from the attacker's.
SUPPORT_SPACING = 2.5
#: Supporter blocks this far from the own goal centre along the ball's line (m).
BLOCK_DISTANCE_M = 0.30
#: Where the supporter waits for a pass (m, team frame) and how far from the attacker it keeps.
SUPPORT_X_M = 0.30
SUPPORT_Y_M = 0.25
#: Shoot when closer than this to the goal (m) with a clear line; else pass or dribble.
SHOOT_RANGE_M = 1.0


class DefaultStrategy:
    """Keeper + attacker (earliest arrival) + supporter; see the module docstring."""

    def __init__(self, team: str, params: Mapping[str, Any], rng: np.random.Generator) -> None:
        self.team = team
        self.shot_speed = float(params.get("shot_speed_mps", actions.SHOT_SPEED_MPS))
        self.aggression = float(params.get("aggression", 1.0))  # scales hit speeds
        self.selector = ArrivalSelector(
            hysteresis_s=float(params.get("hysteresis_s", 0.25)),
            period_ticks=int(params.get("selection_period_ticks", 15)),
        )
        self.striking: set[str] = set()  # robots whose hit is in its strike phase

    def _note_strike(self, robot_id: str, cmd: Command) -> None:
        if isinstance(cmd, PlanTo):
            self.striking.add(robot_id)
        else:
            self.striking.discard(robot_id)

    # --- roles ------------------------------------------------------------------------------
    def decide(self, view: TeamView) -> Mapping[str, Command]:
        if not view.own:
            return {}
        keeper, field_players = view.own[0], view.own[1:]
        out: dict[str, Command] = {keeper.id: self._keeper(view, keeper)}
        if not field_players:
            return out
        attacker_id, intercept = self.selector.select(view, field_players)
        attack: Command | None = None
        for robot in sorted(field_players, key=lambda r: r.id != attacker_id):  # attacker first
            if robot.id == attacker_id:
                cmd = attack = self._attack(view, robot, intercept)
            else:
                cmd = self._support(view, robot, view.robot(attacker_id))
                cmd = self._apart_from(cmd, attack, view.config.robot.size_m)
            out[robot.id] = self._keep_out_of_own_area(view, robot, cmd)
        return out

    @staticmethod
    def _apart_from(cmd: Command, attack: Command | None, size: float) -> Command:
        """The supporter's target moved upfield when it would share the attacker's spot: two
        team-mates pushing for one place near the own goal area shove one of them into it."""
        if not isinstance(cmd, GoToPose) or not isinstance(attack, GoToPose | PlanTo):
            return cmd
        if math.hypot(cmd.x - attack.x, cmd.y - attack.y) >= SUPPORT_SPACING * size:
            return cmd
        return GoToPose(attack.x + SUPPORT_SPACING * size, cmd.y, cmd.theta, cmd.speed_mps)

    @staticmethod
    def _keep_out_of_own_area(view: TeamView, robot: RobotView, cmd: Command) -> Command:
        """Field players stay out of their own goal area: with the keeper in it, a second
        defender there is a penalty. A target inside the area (grown by a robot) is moved to
        its edge; a robot inside leaves it first; one near it and facing into it turns on the
        spot before it follows a Bezier path, which would leave along its heading and dip into
        the area (Fig. 8b's rotation, for the goal area)."""
        _, _, x1, y1 = view.field.goal_area_rect(-1)
        size = view.config.robot.size_m
        edge, side = x1 + AREA_CLEARANCE * size, y1 + AREA_CLEARANCE * size
        if robot.x < x1 + 0.75 * size and abs(robot.y) < y1 + 0.75 * size:  # (nearly) inside
            if robot.x - x1 > abs(robot.y) - y1:  # nearer the front edge than the side
                return GoToPose(edge, robot.y, None)
            return GoToPose(robot.x, math.copysign(side, robot.y), None)
        if isinstance(cmd, PlanTo | GoToPose) and cmd.x < edge and abs(cmd.y) < side:
            if isinstance(cmd, GoToPose):
                return GoToPose(edge, cmd.y, cmd.theta, cmd.speed_mps)
            return GoToPose(edge, cmd.y, None)  # the keeper's ball: wait at the edge
        if not isinstance(cmd, PlanTo):
            return cmd
        near = robot.x < x1 + 2.0 * size and abs(robot.y) < y1 + size
        if near and math.cos(robot.theta) < -0.2:
            # face the target, but never back towards the own goal (cos > 0: no dead lock)
            dy = cmd.y - robot.y
            heading = math.atan2(dy, max(cmd.x - robot.x, 0.5 * abs(dy), 0.05))
            return GoToPose(robot.x, robot.y, heading)
        return cmd

    def _keeper(self, view: TeamView, keeper: RobotView) -> Command:
        f, cfg = view.field, view.config
        bx, by, vx, vy = view.ball
        x_line = -f.half_length + KEEPER_LINE_OFFSET_M
        speed = math.hypot(vx, vy)
        if f.in_goal_area(bx, by) == -1 and speed < KEEPER_CLEAR_SPEED_MPS:
            cmd = actions.hit_command(
                (bx, by),
                actions.clear_aim(view, (bx, by)),
                actions.CLEAR_SPEED_MPS,
                cfg,
                f,
                keeper,
                keeper.id in self.striking,
            )
            self._note_strike(keeper.id, cmd)
            return cmd
        # the ball's straight-line crossing of the keeper's line, or half its y when not coming
        y = by + vy * (x_line - bx) / vx if vx < -0.05 and bx > x_line else by * 0.5
        reach = f.goal_half_width - cfg.robot.size_m / 2.0
        y = min(max(y, -reach), reach)
        return GoToPose(x_line, y, math.pi / 2.0)

    def _attack(self, view: TeamView, robot: RobotView, ball: tuple[float, float]) -> Command:
        cfg, f = view.config, view.field
        goal = (f.half_length, 0.0)
        area = f.goal_area_rect(-1)
        reach = cfg.robot.size_m + KEEPER_BALL_MARGIN_M
        if ball[0] <= area[2] + reach and abs(ball[1]) <= area[3] + reach:
            # the keeper's ball: a second defender in the goal area is a penalty, so wait at
            # the edge of the area, facing out
            y = min(max(ball[1], -area[3]), area[3])
            return GoToPose(area[2] + cfg.robot.size_m, y, None)
        if ball[0] < -0.25:  # clear
            aim, speed = actions.clear_aim(view, ball), actions.CLEAR_SPEED_MPS
        else:
            aim, clear = actions.shot_aim(view, ball, robot.id)
            if clear and math.hypot(goal[0] - ball[0], goal[1] - ball[1]) < SHOOT_RANGE_M:
                speed = self.shot_speed  # shoot at the open part of the goal
            elif (mate := self._pass_target(view, robot, ball)) is not None:  # pass
                aim, speed = mate, actions.PASS_SPEED_MPS
            else:  # dribble towards the goal
                speed = actions.DRIBBLE_SPEED_MPS
        cmd = actions.hit_command(
            ball, aim, speed * self.aggression, cfg, f, robot, robot.id in self.striking
        )
        self._note_strike(robot.id, cmd)
        return cmd

    def _pass_target(
        self, view: TeamView, robot: RobotView, ball: tuple[float, float]
    ) -> tuple[float, float] | None:
        width = view.config.robot.size_m
        for mate in view.own[1:]:
            if mate.id == robot.id or mate.x < ball[0] + 0.15:
                continue
            if actions.line_is_clear(ball, (mate.x, mate.y), view.opponents, width):
                return (mate.x + 0.1, mate.y)  # lead the receiver towards the goal
        return None

    def _support(self, view: TeamView, robot: RobotView, attacker: RobotView) -> Command:
        f = view.field
        bx, by = view.ball.x, view.ball.y
        if bx < 0.0:
            gx = -f.half_length
            dx, dy = bx - gx, by
            d = math.hypot(dx, dy) or 1.0
            x = gx + BLOCK_DISTANCE_M * dx / d
            y = BLOCK_DISTANCE_M * dy / d
            x = max(x, f.goal_area_rect(-1)[2] + 0.06)  # never a second defender in the area
            return GoToPose(x, y, math.atan2(by - y, bx - x))
        side = -1.0 if by >= 0.0 else 1.0
        x = min(SUPPORT_X_M, f.goal_area_rect(1)[0] - 0.08)
        y = side * SUPPORT_Y_M
        if math.hypot(attacker.x - x, attacker.y - y) < 0.15:
            y = -y
        return GoToPose(x, y, 0.0)


__all__ = ["DefaultStrategy", "PlanTo"]
