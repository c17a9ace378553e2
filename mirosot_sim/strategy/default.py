"""The built-in ``default`` team, for any team size: a goalkeeper, an attacker chosen by
earliest arrival, a supporter that blocks or offers a pass, and with more robots defenders and
further supporters (paper Section 2: the nearest robot goes to the ball, an action selection
gives the hit point, direction of hit and hit speed).

Roles each tick, from the play (not from robot numbers), in the team's own frame (own goal at -x):
- keeper: at first the robot every restart puts in the goal area (the lowest number), held
  until it is drawn into the opponents' half with another robot KEEPER_TAKEOVER_M nearer the
  own goal, which then keeps goal; on its goal line,
  following the ball's predicted crossing point, clearing the ball when it rests in the goal area;
- attacker: of the field robots, the one that reaches the ball first by the planner's travel
  time to the intercept point, with hysteresis so the choice does not flicker; it shoots, passes,
  clears or dribbles;
- supporter: blocking between ball and own goal when the ball is in the own half, else waiting
  for a pass in the opponents' half, outside their goal area;
- with four robots or more, the other field robots alternate: defenders (block spots beside
  the supporter's on the ball's line when the ball is in the own half, else holding the own
  half) and further supporters (pass spots spread over the width ahead of the ball). Each spot
  goes to the nearest free robot, and the robots keep their spots until another share of them
  is ROLE_SWITCH_M shorter in all.

A ball that has not moved for STUCK_S (robots crowding it, pinning it at a wall, or no robot
able to line up behind it) is pushed loose along the line the robot reaches it on, before the
referee's stalemate (a free ball) or goalkeeper rule (a penalty) stops play.

Field players do not push: one going to a pose holds rather than drive into a robot it touches
away from the ball (pushing wheels spin, the pushed robot's are dragged: most of a match's
skid), the supporter keeps its distance from the attacker, and nobody shoves an opponent into
its goal area beside its keeper.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np

from mirosot_sim.config import Config
from mirosot_sim.config.schema import bounded, non_negative, positive
from mirosot_sim.field import Field
from mirosot_sim.strategy import actions
from mirosot_sim.strategy.base import RobotView, TeamView
from mirosot_sim.strategy.commands import Command, GoToPose, Hold, PlanTo, WheelSpeeds
from mirosot_sim.strategy.selection import ArrivalSelector
from mirosot_sim.strategy.speeds import SpeedsOf, TeamSpeeds
from mirosot_sim.strike.approach import ALIGNED_COS, LINE_SLOPE, facing_a_wall
from mirosot_sim.strike.model import contact_offset

#: Keeper stands this far in front of its goal line (m): its half diagonal (5.3 cm) and the
#: pilot's wall step (1 cm) and a little. At 5 cm, a keeper turned a few degrees towards its
#: goal line counted as driving into the wall and backed off for 0.2 s (seen: it backed 15 cm
#: away from a ball rolling at it, a goal 1.9 s after the kick-off against strikers).
KEEPER_LINE_OFFSET_M = 0.07
#: The keeper leaves its line to clear a ball slower than this inside its goal area (m/s).
KEEPER_CLEAR_SPEED_MPS = 0.4
#: Balls this close to the own goal area (m, beyond a robot's size) are left to the keeper.
KEEPER_BALL_MARGIN_M = 0.03
#: A field player moving towards an opponent closer than SHOVE_DISTANCE robot sizes (centre
#: to centre, within acos(SHOVE_COS) of its motion) stops when that opponent is within a robot
#: size of its own goal area: shoved in beside its keeper, it is a second defender there (a
#: penalty kick, seen after shots followed up into the opponents' area).
SHOVE_DISTANCE = 1.6
SHOVE_COS = 0.5
SHOVE_MIN_SPEED_MPS = 0.05
#: ... unless the ball is nearer, within acos(BALL_BETWEEN_COS) of the line to it and within
#: BALL_CARRIED_M (m) of the robot's front: a strike carrying the ball.
BALL_BETWEEN_COS = 0.8
BALL_CARRIED_M = 0.02
#: A field player going to a pose stops rather than drive into a robot it touches (centre
#: within PUSH_CONTACT robot sizes, within acos(PUSH_COS) of its way) when the ball is more
#: than PUSH_BALL_M (m) from both.
PUSH_CONTACT = 1.45
PUSH_COS = 0.3
PUSH_BALL_M = 0.10
PUSH_MIN_SPEED_MPS = 0.1
#: Field players keep their targets this many robot sizes outside the own goal area.
AREA_CLEARANCE = 1.75
#: A field player moving towards its own goal faster than NEAR_AREA_APPROACH_MPS (m/s) goes
#: to a target within NEAR_AREA_BAND_M (m) of that line at most NEAR_AREA_SPEED_MPS: one that
#: arrives there at speed overshoots into the area, and a second defender there is a penalty
#: (moving along the area or away from it, it keeps its speed: blocking needs it).
NEAR_AREA_BAND_M = 0.12
NEAR_AREA_SPEED_MPS = 0.25
NEAR_AREA_APPROACH_MPS = 0.05
#: With four robots or more the supporter switches between blocking and waiting for a pass
#: only when the ball is farther than this (m) from the half-way line: the ball's estimate at
#: the centre spot jitters across it, and a supporter whose spot flips between the two
#: (a metre apart) every few ticks swings about at full speed (seen: into its own goal area
#: beside the keeper, a penalty kick 1.2 s after a kick-off).
SUPPORT_MODE_BAND_M = 0.05
#: The supporter's target keeps this many robot sizes from the attacker's.
SUPPORT_SPACING = 2.5
#: Supporter blocks this far from the own goal centre along the ball's line (m): far enough
#: out that an opponent driving at the goal shoves it along the line, not into the goal area.
BLOCK_DISTANCE_M = 0.42
#: The blocking supporter keeps this many robot sizes in front of the own goal area.
BLOCK_CLEARANCE = 2.0
#: When the ball is the keeper's, the attacker waits beside the goal area (this many robot
#: sizes outside its side edge, level with its front edge), out of the way of opponents
#: driving at the ball: a field player waiting in front of the area is shoved into it.
WAIT_BESIDE_AREA = 2.0
#: Where the supporter waits for a pass (m, team frame) and how far from the attacker it keeps.
SUPPORT_X_M = 0.30
SUPPORT_Y_M = 0.25
#: A keeper drawn into the opponents' half hands over to a robot this much nearer the own goal
#: centre (m).
KEEPER_TAKEOVER_M = 0.30
#: The field robots beyond attacker and supporter swap spots only when that shortens their
#: ways to them by this much in all (m): no flicker between near-equal shares.
ROLE_SWITCH_M = 0.15
#: Defenders hold the own half at this fraction of the half length when the ball is upfield.
DEFENDER_HOLD_X = -0.45
#: Further supporters wait this far ahead of the ball (m), spread over the width.
SUPPORT_AHEAD_M = 0.30
#: Shoot when closer than this to the goal (m) with a clear line; else pass or dribble.
SHOOT_RANGE_M = 1.0
#: A robot this close (m, centre to ball) behind the ball and facing it shoots along its line
#: when that goes in, within this fraction of the strike's line tolerance.
LINED_UP_DISTANCE_M = 0.25
LINED_UP_CONE = 0.8
#: Nearer than this (m, centre to ball) a lined-up robot carries the ball at RAM_SPEED_MPS,
#: steering onto the shot's line at RAM_TURN_GAIN (rad/s per rad of heading error). Every
#: speed asked for is scaled to the config's robot (:mod:`mirosot_sim.strategy.speeds`).
RAM_DISTANCE_M = 0.09
RAM_SPEED_MPS = 1.6
RAM_TURN_GAIN = 6.0
#: The ball is stuck when it stays within the referee's stalemate radius for STUCK_S (s): the
#: robot on it (the keeper for the keeper's ball) then pushes it loose at UNSTICK_SPEED_MPS
#: (ball speed wanted), from where it is (no run-up: there was no room for one).
STUCK_S = 3.0
UNSTICK_SPEED_MPS = 1.2
#: A push from closer than this (m, beyond the contact distance) drives straight at the ball.
UNSTICK_RAM_M = 0.12
#: A field player pushes on the wheels only when the point this far (m) ahead along the push
#: is clear of its own goal area (grown by three quarters of a robot).
UNSTICK_PROBE_M = 0.12
#: ... when it is behind the ball (the push's direction within acos(UNSTICK_BEHIND_COS) of
#: the robot-ball line), turning at most PUSH_TURN_RAD_S while it does.
UNSTICK_BEHIND_COS = 0.5
PUSH_TURN_RAD_S = 8.0
#: ... unless it faces a wall it touches (``strike.facing_a_wall``): pinned there, it strikes
#: from a run-up instead.


class _Layout(NamedTuple):
    """The roles' fixed places for one field and robot size (team frame, m), worked out once."""

    size: float  # robot size
    area_x: float  # front edge of the own goal area
    area_y: float  # half its width
    inside_x: float  # a field player with x and |y| below these is (nearly) in the area
    inside_y: float
    near_x: float  # ... and below these near it
    near_y: float
    edge_x: float  # field players' targets stay at x >= edge_x or |y| >= side_y
    side_y: float
    keeper_x: float  # the keeper's line
    keeper_reach: float  # how far off centre the keeper stands at most
    keepers_ball_x: float  # a ball within these of the goal area is the keeper's
    keepers_ball_y: float
    spacing: float  # the supporter keeps this far from the attacker's target
    block_x: float  # the blocking supporter stays in front of this
    support_x: float  # where the supporter waits for a pass
    goal_x: float  # the opponents' goal line
    opponents_near_x: float  # an opponent beyond this and |y| < near_y is near its goal area


def _make_layout(field: Field, config: Config) -> _Layout:
    """The layout of the roles on ``field`` for robots of ``config`` (team frame, m)."""
    _, _, x1, y1 = field.goal_area_rect(-1)
    size = config.robot.size_m
    reach = size + KEEPER_BALL_MARGIN_M
    return _Layout(
        size=size,
        area_x=x1,
        area_y=y1,
        inside_x=x1 + 0.75 * size,
        inside_y=y1 + 0.75 * size,
        near_x=x1 + 2.0 * size,
        near_y=y1 + size,
        edge_x=x1 + AREA_CLEARANCE * size,
        side_y=y1 + AREA_CLEARANCE * size,
        keeper_x=-field.half_length + KEEPER_LINE_OFFSET_M,
        keeper_reach=field.goal_half_width - size / 2.0,
        keepers_ball_x=x1 + reach,
        keepers_ball_y=y1 + reach,
        spacing=SUPPORT_SPACING * size,
        block_x=x1 + BLOCK_CLEARANCE * size,
        support_x=min(SUPPORT_X_M, field.goal_area_rect(1)[0] - 0.08),
        goal_x=field.half_length,
        opponents_near_x=field.goal_area_rect(1)[0] - size,
    )


@dataclass(frozen=True, slots=True)
class DefaultParams:
    """The default team's ``params`` (m/s, s, camera ticks), read strictly by the loader."""

    shot_speed_mps: float = positive(default=actions.SHOT_SPEED_MPS)  # ball speed of a shot
    aggression: float = positive(default=1.0)  # scales every hit speed
    hysteresis_s: float = non_negative(default=0.25)  # hysteresis of the attacker choice
    selection_period_ticks: int = bounded(1, None, default=15)  # re-choose the attacker this often


class DefaultStrategy:
    """Keeper + attacker (earliest arrival) + supporter; see the module docstring."""

    Params: ClassVar[type[DefaultParams]] = DefaultParams

    def __init__(
        self, team: str, params: DefaultParams | Mapping[str, Any], rng: np.random.Generator
    ) -> None:
        from mirosot_sim.strategy.registry import strategy_params

        p = params if isinstance(params, DefaultParams) else strategy_params(type(self), params)
        self.team = team
        self.shot_speed = p.shot_speed_mps
        self.aggression = p.aggression
        self.selector = ArrivalSelector(
            hysteresis_s=p.hysteresis_s, period_ticks=p.selection_period_ticks
        )
        self.strikers: dict[str, actions.Striker] = {}  # each robot's hits, by id
        self._shot_aims: dict[str, float] = {}  # the y of each robot's last shot aim
        self._layout_of: tuple[Field, Config, _Layout] | None = None  # the last view's
        self._speeds = SpeedsOf()  # the speeds asked for, scaled to the view's robot
        self._ball_still: tuple[float, float, float] | None = None  # where and since when (s)
        self.keeper_id: str | None = None  # the keeper's id, held (see KEEPER_TAKEOVER_M)
        self._keeper_held = 0  # ticks left on which nobody takes over (a stale view)
        self.spots_of: dict[str, int] = {}  # with 4+ robots: the field robots' spots, held
        self._blocking: bool | None = None  # with 4+ robots: the supporter blocks (held)

    def _striker(self, robot_id: str) -> actions.Striker:
        striker = self.strikers.get(robot_id)
        if striker is None:
            striker = self.strikers[robot_id] = actions.Striker()
        return striker

    def _layout(self, view: TeamView) -> _Layout:
        """The layout of the view's field and robots (one per match: kept while it is the same)."""
        known = self._layout_of
        if known is None or known[0] is not view.field or known[1] is not view.config:
            known = self._layout_of = (
                view.field,
                view.config,
                _make_layout(view.field, view.config),
            )
        return known[2]

    def _stuck(self, view: TeamView) -> bool:
        """Whether the ball has stayed within the stalemate radius for STUCK_S (a restart
        starts the count again)."""
        bx, by = view.ball.x, view.ball.y
        still = self._ball_still
        radius = view.config.rules.stalemate_radius_m
        if (
            still is None
            or view.restart is not None
            or math.hypot(bx - still[0], by - still[1]) > radius
        ):
            self._ball_still = (bx, by, view.t_s)
            return False
        return view.t_s - still[2] >= STUCK_S

    def _unstick(
        self, view: TeamView, layout: _Layout, robot: RobotView, ball: tuple[float, float]
    ) -> Command:
        """Push a stuck ball loose along the robot-ball line, with no part into a wall the ball
        is against, back towards the own goal line or along it into the own goal area; from
        behind the ball and close a push on the wheels, else a hit from where it can line up."""
        bx, by = ball
        dx, dy = bx - robot.x, by - robot.y
        wall_x = view.field.half_length - layout.size
        wall_y = view.field.half_width - layout.size
        if abs(by) > wall_y and dy * by > 0.0:
            dy = 0.0
        if abs(bx) > wall_x and dx * bx > 0.0:
            dx = 0.0
        if dx < 0.0 and bx < 0.0:  # in the own half: never back towards the own goal
            dx = 0.0
        if bx < layout.near_x and abs(by) >= layout.area_y and dy * by < 0.0:
            dy = 0.0  # beside the own goal area: never along the goal line into it
        if dx == 0.0 and dy == 0.0:
            dx, dy = -bx, -by  # pinned into a wall or corner: towards the centre spot
        d = math.hypot(dx, dy) or 1.0
        aim = (bx + dx / d, by + dy / d)
        distance = math.hypot(bx - robot.x, by - robot.y)
        behind = (bx - robot.x) * dx + (by - robot.y) * dy >= UNSTICK_BEHIND_COS * distance * d
        gap = distance - contact_offset(view.config, view.field)
        # a field player's push must not carry it into its own goal area
        px, py = robot.x + UNSTICK_PROBE_M * dx / d, robot.y + UNSTICK_PROBE_M * dy / d
        into_area = px < layout.inside_x and abs(py) < layout.inside_y
        pinned = _facing_a_wall(view, robot)
        if (
            behind
            and gap < UNSTICK_RAM_M
            and (robot.id == self.keeper_id or not into_area)
            and not pinned
        ):
            return _push(view, robot, ball, aim)
        unstick = self._speeds(view.config).ball(UNSTICK_SPEED_MPS)
        return self._striker(robot.id).hit(ball, aim, unstick, view, robot)

    # --- roles ------------------------------------------------------------------------------
    def decide(self, view: TeamView) -> Mapping[str, Command]:
        if not view.own:
            return {}
        layout = self._layout(view)
        keeper = self._choose_keeper(view)
        field_players = tuple(r for r in view.own if r is not keeper)
        stuck = self._stuck(view)
        out: dict[str, Command] = {keeper.id: self._keeper(view, layout, keeper, stuck)}
        if not field_players:
            return out
        attacker_id, intercept = self.selector.select(view, field_players)
        bx, by = view.ball.x, view.ball.y
        if stuck and not (bx <= layout.keepers_ball_x and abs(by) <= layout.keepers_ball_y):
            # the field player nearest the stuck ball pushes it loose
            attacker = min(field_players, key=lambda r: math.hypot(r.x - bx, r.y - by))
            attacker_id = attacker.id
            attack = self._unstick(view, layout, attacker, (bx, by))
        else:
            attacker = field_players[0]
            for r in field_players:
                if r.id == attacker_id:
                    attacker = r
                    break
            attack = self._attack(view, layout, attacker, intercept)
        attack = out[attacker_id] = self._clear_of_own_area(layout, attacker, attack)
        others = [r for r in field_players if r is not attacker]
        if len(others) > 1:
            self._extra_roles(view, layout, attacker, others, out)
        for robot in others:
            if robot.id not in out:
                cmd = self._clear_of_own_area(layout, robot, self._support(view, layout, attacker))
                out[robot.id] = self._apart_from(cmd, attack, attacker, layout)
            else:
                out[robot.id] = self._apart_from(out[robot.id], attack, attacker, layout)
        for robot in field_players:
            if _shoving(view, layout, robot):
                out[robot.id] = WheelSpeeds(0.0, 0.0)
            elif _pushing(view, robot, out[robot.id]):
                out[robot.id] = Hold()
        return out

    def _choose_keeper(self, view: TeamView) -> RobotView:
        """The keeper: at first the team's lowest number (each restart puts it in its goal
        area), held until it is in the opponents' half and another robot is KEEPER_TAKEOVER_M
        nearer the own goal centre. After a restart the view shows where the robots were before
        the placement (for the camera's latency; at half time at the other end), so the keeper
        is held until it shows them."""
        own = view.own
        gx = -view.field.half_length
        keeper = own[0]
        for r in own:
            if r.id == self.keeper_id:
                keeper = r
                break
        if view.restart is not None:
            self._keeper_held = view.config.vision.latency_frames + 1
        if self._keeper_held > 0 and keeper.id == self.keeper_id:
            self._keeper_held -= 1
            return keeper
        self._keeper_held = 0
        if keeper.x > 0.0:
            away = math.hypot(keeper.x - gx, keeper.y)
            nearest = min(own, key=lambda r: math.hypot(r.x - gx, r.y))
            if math.hypot(nearest.x - gx, nearest.y) < away - KEEPER_TAKEOVER_M:
                keeper = nearest
        self.keeper_id = keeper.id
        return keeper

    def _extra_roles(
        self,
        view: TeamView,
        layout: _Layout,
        attacker: RobotView,
        others: list[RobotView],
        out: dict[str, Command],
    ) -> None:
        """Commands in ``out`` for ``others`` (two or more field robots besides the attacker):
        the supporter's target of a three-a-side team and the spots of :meth:`_spots`, each
        spot to the nearest robot, the shares held unless another is ROLE_SWITCH_M shorter."""
        bx = view.ball.x
        if self._blocking is None or abs(bx) > SUPPORT_MODE_BAND_M:
            self._blocking = bx < 0.0
        main = self._support(view, layout, attacker, self._blocking)
        assert isinstance(main, GoToPose)
        spots = [(main.x, main.y, main.theta or 0.0), *self._spots(view, layout, len(others))]

        def cost(share: Mapping[str, int]) -> float:
            total = 0.0
            for r in others:
                x, y, _ = spots[share[r.id]]
                total += math.hypot(x - r.x, y - r.y)
            return total

        held = {r.id: self.spots_of.get(r.id, -1) for r in others}
        valid = all(0 <= k < len(spots) for k in held.values())
        valid = valid and len(set(held.values())) == len(held)
        fresh = _nearest_share(others, spots)
        share = held if valid and cost(held) <= cost(fresh) + ROLE_SWITCH_M else fresh
        self.spots_of = dict(share)
        for r in others:
            k = share[r.id]
            cmd = main if k == 0 else GoToPose(*spots[k])
            out[r.id] = self._clear_of_own_area(layout, r, cmd)

    def _spots(
        self, view: TeamView, layout: _Layout, count: int
    ) -> list[tuple[float, float, float]]:
        """``count - 1`` spots for the field robots beyond attacker and supporter, alternately a
        defender's and a further supporter's (team frame: x, y, heading)."""
        bx, by = view.ball.x, view.ball.y
        hl, hw = view.field.half_length, view.field.half_width
        size = layout.size
        y_max = hw - 2.0 * size
        gx = -layout.goal_x
        dx, dy = bx - gx, by
        d = math.hypot(dx, dy) or 1.0
        spacing = layout.spacing
        out: list[tuple[float, float, float]] = []
        defenders = supporters = 0
        for k in range(count - 1):
            if k % 2 == 0:  # a defender
                defenders += 1
                j = (defenders + 1) // 2 * (1 if defenders % 2 else -1)  # +1, -1, +2, -2 ...
                if bx < 0.0:  # beside the supporter's block, on the ball's line
                    nx, ny = -dy / d, dx / d
                    x = gx + BLOCK_DISTANCE_M * dx / d + j * spacing * nx
                    y = BLOCK_DISTANCE_M * dy / d + j * spacing * ny
                    x = max(x, layout.block_x)
                else:  # hold the own half
                    x = DEFENDER_HOLD_X * hl
                    y = j * hw / 3.0 + 0.5 * by
                y = min(max(y, -y_max), y_max)
                out.append((x, y, math.atan2(by - y, bx - x)))
            else:  # a further supporter: ahead of the ball, spread over the width
                supporters += 1
                x = min(max(bx, 0.0) + SUPPORT_AHEAD_M, layout.opponents_near_x - 2.0 * size)
                side = -1.0 if by >= 0.0 else 1.0
                lane = (supporters + 1) // 2 * (1 if supporters % 2 else -1)
                y = side * SUPPORT_Y_M + lane * (hw / 2.0)
                y = min(max(y, -y_max), y_max)
                out.append((x, y, 0.0))
        return out

    @staticmethod
    def _apart_from(cmd: Command, attack: Command, attacker: RobotView, layout: _Layout) -> Command:
        """The supporter's target (kept out of the own area) moved upfield when it would share
        the attacker's spot or lie where the attacker is: two team-mates pushing for one place
        (a block beside the own goal area and a run-up to a ball in the corner, both on the
        area's edge) skid, and shove one of them into the area."""
        if not isinstance(cmd, GoToPose):
            return cmd
        spacing = layout.spacing
        near = math.hypot(cmd.x - attacker.x, cmd.y - attacker.y) < spacing
        x = attacker.x  # the spot furthest upfield
        if isinstance(attack, GoToPose | PlanTo):
            near = near or math.hypot(cmd.x - attack.x, cmd.y - attack.y) < spacing
            x = max(x, attack.x)
        if not near:
            return cmd
        return GoToPose(x + spacing, cmd.y, cmd.theta, cmd.speed_mps)

    @classmethod
    def _clear_of_own_area(cls, layout: _Layout, robot: RobotView, cmd: Command) -> Command:
        """A field player's command kept out of its own goal area, and slow towards it."""
        cmd = cls._keep_out_of_own_area(layout, robot, cmd)
        if (
            isinstance(cmd, GoToPose)
            and robot.vx < -NEAR_AREA_APPROACH_MPS
            and cmd.x < layout.edge_x + NEAR_AREA_BAND_M
            and abs(cmd.y) < layout.side_y + NEAR_AREA_BAND_M
        ):
            speed = NEAR_AREA_SPEED_MPS if cmd.speed_mps is None else cmd.speed_mps
            return GoToPose(cmd.x, cmd.y, cmd.theta, min(speed, NEAR_AREA_SPEED_MPS))
        return cmd

    @staticmethod
    def _keep_out_of_own_area(layout: _Layout, robot: RobotView, cmd: Command) -> Command:
        """Field players stay out of their own goal area: with the keeper in it, a second
        defender there is a penalty. A target inside the area (grown by a robot) is moved to
        its edge; a robot inside leaves it first; one near it and facing into it turns on the
        spot before it follows a Bezier path, which would leave along its heading and dip into
        the area (Fig. 8b's rotation, for the goal area)."""
        x, y = robot.x, robot.y
        if x < layout.inside_x and abs(y) < layout.inside_y:  # (nearly) inside
            if x - layout.area_x > abs(y) - layout.area_y:  # nearer the front edge than the side
                return GoToPose(layout.edge_x, y, None)
            return GoToPose(x, math.copysign(layout.side_y, y), None)
        if isinstance(cmd, GoToPose):
            if cmd.x < layout.edge_x and abs(cmd.y) < layout.side_y:
                return GoToPose(layout.edge_x, cmd.y, cmd.theta, cmd.speed_mps)
            if cmd.x < layout.edge_x and _crosses_area(layout, x, y, cmd.x, cmd.y):
                # to the other side of the area (beside it): out to its edge first, or the
                # straight way there runs along the area's front edge and grazes it
                return GoToPose(layout.edge_x, cmd.y, None, cmd.speed_mps)
            return cmd
        if not isinstance(cmd, PlanTo):
            return cmd
        if cmd.x < layout.edge_x and abs(cmd.y) < layout.side_y:
            return GoToPose(layout.edge_x, cmd.y, None)  # the keeper's ball: wait at the edge
        if x < layout.near_x and abs(y) < layout.near_y and math.cos(robot.theta) < -0.2:
            # near the area and facing into it: face the target, but never back towards the
            # own goal (cos > 0: no dead lock)
            dy = cmd.y - y
            heading = math.atan2(dy, max(cmd.x - x, 0.5 * abs(dy), 0.05))
            return GoToPose(x, y, heading)
        return cmd

    def _keeper(self, view: TeamView, layout: _Layout, keeper: RobotView, stuck: bool) -> Command:
        bx, by, vx, vy = view.ball
        x_line = layout.keeper_x
        keepers = bx <= layout.keepers_ball_x and abs(by) <= layout.keepers_ball_y
        if keepers and stuck:
            return self._unstick(view, layout, keeper, (bx, by))
        if math.hypot(vx, vy) < KEEPER_CLEAR_SPEED_MPS and keepers:
            # in the area or just outside it, where the field players leave it to the keeper
            clear = self._speeds(view.config).ball(actions.CLEAR_SPEED_MPS)
            return self._striker(keeper.id).hit(
                (bx, by), actions.clear_aim(view, (bx, by)), clear, view, keeper
            )
        # the ball's straight-line crossing of the keeper's line, or half its y when not coming
        y = by + vy * (x_line - bx) / vx if vx < -0.05 and bx > x_line else by * 0.5
        reach = layout.keeper_reach
        y = min(max(y, -reach), reach)
        return GoToPose(x_line, y, math.pi / 2.0)

    def _attack(
        self, view: TeamView, layout: _Layout, robot: RobotView, ball: tuple[float, float]
    ) -> Command:
        bx, by = ball
        if _keepers_ball(layout, ball):
            # the keeper's ball: a second defender in the goal area is a penalty, so wait
            # beside the area on the ball's side, out of the opponents' way to the ball
            y = math.copysign(layout.area_y + WAIT_BESIDE_AREA * layout.size, by)
            return GoToPose(layout.area_x, y, None)
        if bx < -0.25:  # clear
            aim, speed = actions.clear_aim(view, ball), actions.CLEAR_SPEED_MPS
        else:
            last = self._shot_aims.get(robot.id)
            aim, clear = actions.shot_aim(view, ball, robot.id, last)
            self._shot_aims[robot.id] = aim[1]
            in_range = math.hypot(layout.goal_x - bx, 0.0 - by) < SHOOT_RANGE_M
            lined_up = _lined_up_aim(view, robot, ball, aim) if in_range else None
            if lined_up is not None:  # behind the ball already: shoot now, no lining up
                near = math.hypot(bx - robot.x, by - robot.y) < RAM_DISTANCE_M
                if near and actions.line_is_clear(ball, lined_up, view.opponents, layout.size):
                    # (a robot on the line would pin the ball against it: a stalemate)
                    return _ram(view, robot, ball, lined_up)
                aim, speed = lined_up, self.shot_speed
            elif clear and in_range:
                speed = self.shot_speed  # shoot at the open part of the goal
            elif (mate := self._pass_target(view, robot, ball)) is not None:  # pass
                aim, speed = mate, actions.PASS_SPEED_MPS
            else:  # dribble towards the goal
                speed = actions.DRIBBLE_SPEED_MPS
        speed = self._speeds(view.config).ball(speed * self.aggression)
        return self._striker(robot.id).hit(ball, aim, speed, view, robot)

    def _pass_target(
        self, view: TeamView, robot: RobotView, ball: tuple[float, float]
    ) -> tuple[float, float] | None:
        width = view.config.robot.size_m
        for mate in view.own:
            if mate.id in (robot.id, self.keeper_id) or mate.x < ball[0] + 0.15:
                continue
            if actions.line_is_clear(ball, (mate.x, mate.y), view.opponents, width):
                return (mate.x + 0.1, mate.y)  # lead the receiver towards the goal
        return None

    def _support(
        self, view: TeamView, layout: _Layout, attacker: RobotView, blocking: bool | None = None
    ) -> Command:
        """Block between ball and own goal (``blocking``; None: when the ball is in the own
        half), else wait for a pass in the opponents' half."""
        bx, by = view.ball.x, view.ball.y
        if bx < 0.0 if blocking is None else blocking:
            gx = -layout.goal_x
            dx, dy = bx - gx, by
            d = math.hypot(dx, dy) or 1.0
            x = gx + BLOCK_DISTANCE_M * dx / d
            y = BLOCK_DISTANCE_M * dy / d
            x = max(x, layout.block_x)  # never a second defender in the area
            return GoToPose(x, y, math.atan2(by - y, bx - x))
        side = -1.0 if by >= 0.0 else 1.0
        x = layout.support_x
        y = side * SUPPORT_Y_M
        if math.hypot(attacker.x - x, attacker.y - y) < 0.15:
            y = -y
        return GoToPose(x, y, 0.0)


def _nearest_share(
    robots: list[RobotView], spots: list[tuple[float, float, float]]
) -> dict[str, int]:
    """Each robot's spot (index): the shortest robot-spot way first, then the next among the
    free ones (greedy; ties by robot order, then spot order)."""
    pairs = sorted(
        (math.hypot(r.x - s[0], r.y - s[1]), i, k)
        for i, r in enumerate(robots)
        for k, s in enumerate(spots)
    )
    share: dict[str, int] = {}
    used: set[int] = set()
    for _, i, k in pairs:
        rid = robots[i].id
        if rid in share or k in used:
            continue
        share[rid] = k
        used.add(k)
    return share


def _crosses_area(layout: _Layout, x0: float, y0: float, x1: float, y1: float) -> bool:
    """Whether the straight way from (x0, y0) to (x1, y1) (team frame, m) passes through the
    own goal area grown by three quarters of a robot (Liang-Barsky clipping)."""
    dx, dy = x1 - x0, y1 - y0
    t0, t1 = 0.0, 1.0
    for p, q in (
        (dx, layout.inside_x - x0),
        (dy, layout.inside_y - y0),
        (-dy, layout.inside_y + y0),
    ):
        if p == 0.0:
            if q < 0.0:
                return False
        elif p > 0.0:
            t1 = min(t1, q / p)
        else:
            t0 = max(t0, q / p)
    return t0 < t1


def _keepers_ball(layout: _Layout, ball: tuple[float, float]) -> bool:
    """Whether ``ball`` (team frame, m) is in or just outside the own goal area: the keeper's."""
    return ball[0] <= layout.keepers_ball_x and abs(ball[1]) <= layout.keepers_ball_y


def _shoving(view: TeamView, layout: _Layout, robot: RobotView) -> bool:
    """Whether ``robot`` drives into an opponent that is near its own goal area, not yet in it
    (see SHOVE_DISTANCE)."""
    speed = math.hypot(robot.vx, robot.vy)
    reach = SHOVE_DISTANCE * layout.size
    if speed < SHOVE_MIN_SPEED_MPS or robot.x < layout.opponents_near_x - reach:
        return False
    for other in view.opponents:
        if other.x < layout.opponents_near_x or abs(other.y) > layout.near_y:
            continue  # not near the area
        if other.x > layout.opponents_near_x + layout.size and abs(other.y) < layout.area_y:
            continue  # in it already: their keeper (a shove does not add a defender)
        dx, dy = other.x - robot.x, other.y - robot.y
        d = math.hypot(dx, dy)
        if d < reach and robot.vx * dx + robot.vy * dy > SHOVE_COS * speed * d:
            return not _ball_between(view, robot, dx, dy, d)
    return False


def _pushing(view: TeamView, robot: RobotView, cmd: Command) -> bool:
    """Whether ``robot``, going to a pose (not striking the ball), would drive into a robot it
    touches (centre within PUSH_CONTACT robot sizes, within acos(PUSH_COS) of the way to its
    target, the target beyond it) with the ball away from both: wheels pushing a robot spin,
    and the pushed one's are dragged (the skid of most robot-robot contacts)."""
    if not isinstance(cmd, GoToPose):
        return False
    size = view.config.robot.size_m
    ux, uy = cmd.x - robot.x, cmd.y - robot.y
    u = math.hypot(ux, uy)
    contact = PUSH_CONTACT * size
    if u < 0.5 * size:
        return False
    bx, by = view.ball.x, view.ball.y
    if math.hypot(bx - robot.x, by - robot.y) < PUSH_BALL_M:
        return False
    x, y, vx, vy = robot.x, robot.y, robot.vx, robot.vy
    v = math.hypot(vx, vy)
    for others in (view.own, view.opponents):
        for other in others:
            if other is robot:
                continue
            dx, dy = other.x - x, other.y - y
            d = math.hypot(dx, dy)
            if d < contact and (
                dx * ux + dy * uy > PUSH_COS * d * u
                or (v > PUSH_MIN_SPEED_MPS and dx * vx + dy * vy > PUSH_COS * d * v)
            ):
                return math.hypot(bx - other.x, by - other.y) >= PUSH_BALL_M
    return False


def _ball_between(view: TeamView, robot: RobotView, dx: float, dy: float, d: float) -> bool:
    """Whether the ball lies on the way from ``robot`` to an opponent ``(dx, dy)`` (m, ``d``
    apart): a strike through the ball (a penalty kick at a keeper come out), not a shove."""
    bx, by = view.ball.x - robot.x, view.ball.y - robot.y
    b = math.hypot(bx, by)
    carried = b < contact_offset(view.config, view.field) + BALL_CARRIED_M
    return carried and b < d and bx * dx + by * dy > BALL_BETWEEN_COS * b * d


def _facing_a_wall(view: TeamView, robot: RobotView) -> bool:
    """Whether ``robot`` may have a corner on a wall and faces into it
    (:func:`~mirosot_sim.strike.approach.facing_a_wall`, the pilot's test for a pose): pushing
    on the wheels it can neither go on nor turn; a strike backs off first."""
    reach = view.config.robot.size_m * math.sqrt(2.0) / 2.0
    return facing_a_wall(view.field, robot.x, robot.y, robot.theta, reach)


def _ram(
    view: TeamView, robot: RobotView, ball: tuple[float, float], aim: tuple[float, float]
) -> WheelSpeeds:
    """Drive through the ball towards ``aim``, steering onto the line: a robot this close
    behind the ball has no room for a strike's run-up (a plan to the contact point at strike
    speed from here loops round), so it carries the ball instead."""
    heading = math.atan2(aim[1] - ball[1], aim[0] - ball[0])
    error = (heading - robot.theta + math.pi) % (2.0 * math.pi) - math.pi
    turn = RAM_TURN_GAIN * error * view.config.robot.wheel_track_m / 2.0
    speeds = TeamSpeeds.of(view.config)
    ram = speeds.drive(RAM_SPEED_MPS)
    return speeds.wheels(ram - turn, ram + turn)


def _push(
    view: TeamView, robot: RobotView, ball: tuple[float, float], aim: tuple[float, float]
) -> WheelSpeeds:
    """Drive into the ball towards ``aim``: turning on the spot while facing away from the
    line, faster ahead the better it faces it (cos^2 of the heading error)."""
    heading = math.atan2(aim[1] - ball[1], aim[0] - ball[0])
    error = (heading - robot.theta + math.pi) % (2.0 * math.pi) - math.pi
    speeds = TeamSpeeds.of(view.config)
    ahead = speeds.drive(RAM_SPEED_MPS) * max(math.cos(error), 0.0) ** 2
    turn = min(max(RAM_TURN_GAIN * error, -PUSH_TURN_RAD_S), PUSH_TURN_RAD_S)
    turn *= view.config.robot.wheel_track_m / 2.0
    return speeds.wheels(ahead - turn, ahead + turn)


def _lined_up_aim(
    view: TeamView, robot: RobotView, ball: tuple[float, float], aim: tuple[float, float]
) -> tuple[float, float] | None:
    """A point in the opponents' goal mouth that ``robot`` strikes the ball at straight away,
    as near ``aim`` as that allows, or None.

    A robot close behind the ball and facing it strikes without going round it when the shot
    leaves within the strike's line tolerance (``LINE_SLOPE``) of the robot-ball line:
    under pressure (a penalty kick, three opponents closing in) that beats lining up for the
    best corner, which the opponents use to take the ball."""
    bx, by = ball
    dx, dy = bx - robot.x, by - robot.y
    distance = math.hypot(dx, dy)
    if dx <= 0.0 or distance > LINED_UP_DISTANCE_M:
        return None
    base = math.atan2(dy, dx)
    if math.cos(robot.theta - base) < ALIGNED_COS:
        return None
    half = LINED_UP_CONE * math.atan(LINE_SLOPE)
    want = math.atan2(aim[1] - by, aim[0] - bx)
    theta = min(max(want, base - half), base + half)
    goal_x = view.field.half_length
    if math.cos(theta) <= 0.0:
        return None
    y = by + math.tan(theta) * (goal_x - bx)
    mouth = view.field.goal_half_width - view.config.ball.diameter_m
    if abs(y) > mouth:
        return None
    return (goal_x, y)


__all__ = ["DefaultStrategy", "PlanTo"]
