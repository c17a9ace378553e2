"""The referee: enforces the FIRA MiroSot laws on snapshots of the truth and returns decisions.

Pure Python (metres, seconds, radians; simulated time only). The referee reads snapshots and never
touches the world: each :class:`Decision` lists the events to record and the placement (robots and
ball, at rest) that the match loop applies, and says whether the match is over.

Calls from the match loop:

- at the start: ``initial_kickoff()``;
- every camera tick: ``observe(snapshot, goal_side)`` -> Decision or None. ``goal_side`` is the
  goal (+1/-1, 0 for none) the ball was wholly inside at some physics substep of the tick: the
  world tests ``Field.ball_in_goal`` every substep and keeps the first side it finds (a fast ball
  could be in the goal at one substep and bounce out by the tick's end); ``observe`` applies the
  same test to the tick's last snapshot.

Ends: home defends the goal at -x in the first half; the teams change ends at half time. A goal
in the goal at ``side`` scores for the team attacking it, i.e. not the team defending it.

Laws enforced, in the order they are checked each tick (the first that applies decides):

1. goal (``rules.goals``): score, then kick-off for the team that conceded;
2. end of half at ``rules.half_duration_s``: half time (ends change, kick-off by the team that
   did not kick off the first half) or, after ``rules.halves``, full time;
   -- then, not within ``RESTART_GRACE_S`` after a restart: --
3. penalty kick (``rules.penalty_kick``) when more than one robot of a team is in its own goal
   area (a robot counts when more than half of its footprint is inside);
4. goal kick (``rules.goal_kick``) when more than one robot of a team is in the opponent's goal
   area;
   3b, 4b. on a field with a penalty area (the middle league's): penalty kick when more than
   ``rules.penalty_area_defenders`` robots of a team are in its own penalty area, goal kick when
   more than ``rules.penalty_area_attackers`` are in the opponent's, each only while the ball is
   in that penalty area (0: no such law; a robot counts when its centre is inside);
5. stalemate: the ball has not left a circle of ``rules.stalemate_radius_m`` around where the
   current stalemate window began for ``rules.stalemate_s``: goal kick (``rules.goal_kick``) when
   the ball is in a goal area, else free ball (``rules.free_ball``) at the ball's quarter's mark;
6. goalkeeper (``rules.penalty_kick`` and ``rules.goalkeeper_rule``): the ball has stayed in a
   goal area for ``GOALKEEPER_CLEAR_S`` while that team has a goalkeeper (a robot in its own goal
   area): penalty kick for the attackers. A ball that did not move at all is a stalemate (5)
   instead, which is checked first.

Timing and placement options of ``rules`` (their defaults are the laws above; the preset
``configs/vssreferee.yaml`` sets them as the league's referee program, VSSReferee, judges):

- ``area_fouls_need_ball``: laws 3 and 4 only while the ball is in that goal area too;
- ``area_foul_delay_s``: laws 3 and 4 (and 3b, 4b) only once their condition has held that long
  without a break (the timer of each team and area restarts whenever it does not hold);
- ``stalemate_speed_mps`` (> 0): law 5's window restarts whenever the ball is faster than this,
  instead of when it leaves the circle;
- ``stalemate_in_goal_area: penalty``: law 5 in a goal area is a penalty kick for the attackers
  unless a robot of each team is within 1.5 robot sizes of the ball (a disputed ball: the goal
  kick).

The ball is "in" a goal area when its centre is. When both teams offend on the same tick, home's
offence is judged first. The clock does not stop at stoppages. With ``rules.kickoff`` off, no
kick-off formation is placed: after a goal or at half time only the ball goes back to the centre
spot, and ``initial_kickoff`` places nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mirosot_sim.config.schema import Config, RulesConfig
from mirosot_sim.field import Field
from mirosot_sim.match.clock import TIME_TOLERANCE_S, MatchClock
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.formations import Formations, Placement, own_side
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import AWAY, HOME, other_team, team_of

RESTART_GRACE_S = 1.0
"""After a restart the area and stalemate laws wait this long (s) before they are enforced, so
that robots the loop does not teleport can leave the areas: a robot at rest needs about 0.4 s to
cover a goal area's 15 cm depth at a_t = 2 m/s^2, more when it must turn first. Our choice; the
laws leave it to the human referee. Goals and the clock are never suspended."""

DISPUTE_ROBOT_SIZES = 1.5
"""A stalemate in a goal area is disputed (``rules.stalemate_in_goal_area: penalty``) when a
robot of each team is within this many robot sizes of the ball (VSSReferee's distance)."""

GOALKEEPER_CLEAR_S = 10.0
"""The goalkeeper must clear the ball out of its goal area within this time (s): the FIRA MiroSot
laws award a penalty kick when it keeps the ball there longer (``docs/field-and-rules.md``)."""

CENTRE_SPOT = (0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Decision:
    """What the referee wants done: record ``events``, apply ``placement`` (robots and ball at
    rest; None: leave everything where it is), and stop when ``match_over``."""

    events: tuple[Event, ...]
    placement: Placement | None = None
    match_over: bool = False


class Referee:
    """The state of the laws over one match: score, half, ends, clock and the rule timers."""

    def __init__(
        self,
        field: Field,
        rules: RulesConfig,
        robot_size: float,
        ball_radius: float,
        *,
        first_kickoff: str = HOME,
        robots_per_team: int = 3,
    ) -> None:
        self.field = field
        self.rules = rules
        self.robot_size = robot_size
        self.ball_radius = ball_radius
        self.first_kickoff = first_kickoff
        self.formations = Formations(
            field, robot_size, ball_radius, robots_per_team, rules.free_ball_distance_m
        )
        self.clock = MatchClock(rules.half_duration_s, rules.halves)
        self.home_side = -1
        self.match_over = False
        self._score: dict[str, int] = {HOME: 0, AWAY: 0}
        # geometry, unpacked once for the per-tick tests
        self._goal_line_x = field.half_length
        self._area_front_x = field.half_length - field.config.goal_area_depth_m
        self._area_half_width = field.config.goal_area_width_m / 2.0
        self._robot_half = robot_size / 2.0
        self._robot_reach = robot_size / math.sqrt(2.0)  # half diagonal
        self._stalemate_radius_sq = rules.stalemate_radius_m**2
        self._stalemate_speed_sq = rules.stalemate_speed_mps**2  # 0: the radius law
        if self._stalemate_speed_sq > 0.0:
            self._stalemate_radius_sq = math.inf  # the window follows the ball's speed alone
        self._timed_areas = rules.area_foul_delay_s > 0.0 or rules.area_fouls_need_ball
        # since when each count of _count_in_areas (home_own, away_own, home_opp, away_opp) has
        # been a crowding (rules.area_foul_delay_s)
        self._area_since_s: dict[int, float] = {}
        # since when each crowding of laws 3b and 4b ("defenders"/"attackers", the area's side)
        self._penalty_area_since_s: dict[tuple[str, int], float] = {}
        self._stalemate_due_s = rules.stalemate_s - TIME_TOLERANCE_S
        self._keeper_due_s = GOALKEEPER_CLEAR_S - TIME_TOLERANCE_S
        self._scan_areas = rules.penalty_kick or rules.goal_kick
        self._keeper_rule = rules.penalty_kick and rules.goalkeeper_rule
        big = field.config.penalty_area_depth_m > 0.0 and field.config.penalty_area_width_m > 0.0
        self._max_defenders = rules.penalty_area_defenders if big and rules.penalty_kick else 0
        self._max_attackers = rules.penalty_area_attackers if big and rules.goal_kick else 0
        self._big_front_x = field.half_length - field.config.penalty_area_depth_m
        self._big_half_width = field.config.penalty_area_width_m / 2.0
        self._robot_ids: tuple[str, ...] = ()
        self._is_home: list[bool] = []
        # rule timers
        self._grace_until_s = -math.inf
        self._anchor: tuple[float, float] | None = None  # where the stalemate window began
        self._anchor_t_s = 0.0
        self._ball_area = 0  # goal area the ball is in (+1/-1/0) and since when
        self._ball_area_since_s = 0.0

    @classmethod
    def from_config(cls, config: Config, *, first_kickoff: str = HOME) -> Referee:
        return cls(
            Field(config.field),
            config.rules,
            config.robot.size_m,
            config.ball.diameter_m / 2.0,
            first_kickoff=first_kickoff,
            robots_per_team=config.robots_per_team,
        )

    # --- state ------------------------------------------------------------------------------
    @property
    def score(self) -> dict[str, int]:
        """Goals per team (a copy)."""
        return dict(self._score)

    def goals(self, team: str) -> int:
        """``team``'s goals so far (``score`` without its copy)."""
        return self._score[team]

    @property
    def half(self) -> int:
        return self.clock.half

    def defending_team(self, side: int) -> str:
        """The team defending the goal at ``side`` (+1/-1) in the current half."""
        return HOME if side == self.home_side else AWAY

    def attacking_team(self, side: int) -> str:
        """The team attacking the goal at ``side``: the one that scores there."""
        return other_team(self.defending_team(side))

    def goalkeeper(self, snapshot: Snapshot, team: str) -> str | None:
        """The team's goalkeeper: its first robot (in ``robot_ids`` order) that is more than half
        inside its own goal area, None when it has none there."""
        side = own_side(team, self.home_side)
        for rid, (x, y, theta) in zip(
            snapshot.robot_ids, snapshot.robot_pose.tolist(), strict=True
        ):
            if team_of(rid) == team and self.robot_area(x, y, theta) == side:
                return rid
        return None

    # --- per camera tick --------------------------------------------------------------------
    def initial_kickoff(self, t_s: float = 0.0) -> Decision:
        """The kick-off that starts the match at ``t_s`` (first half, ``first_kickoff`` kicks)."""
        self.clock.start(t_s)
        if not self.rules.kickoff:
            self._grace_until_s = t_s + RESTART_GRACE_S
            self._anchor = None  # set from the first snapshot
            return Decision(())
        return self._kickoff(t_s, self.first_kickoff, [])

    def observe(self, snapshot: Snapshot, goal_side: int = 0) -> Decision | None:
        """Judge one camera tick. ``goal_side``: the goal the ball was wholly inside at some
        substep of this tick (the world's ``step_tick`` result), 0 for none."""
        if self.match_over:
            return None
        t = snapshot.t_s
        bx, by = snapshot.ball_position.tolist()

        # 1. goal, 2. end of half
        if self.rules.goals:
            side = goal_side or self.field.ball_in_goal(bx, by, self.ball_radius)
            if side:
                return self._goal(t, side)
        if self.clock.half_over(t):
            return self._end_of_half(t, [])
        area = self._follow_ball(t, bx, by)
        if self._stalemate_speed_sq > 0.0:
            vx, vy = snapshot.ball_velocity.tolist()
            if vx * vx + vy * vy > self._stalemate_speed_sq:
                self._anchor, self._anchor_t_s = (bx, by), t
        if t < self._grace_until_s:
            return None
        return self._judge_play(snapshot, t, area, bx, by)

    def _follow_ball(self, t: float, bx: float, by: float) -> int:
        """Update the rule timers from the ball at (bx, by): the goal area it is in (returned,
        +1/-1/0) and since when, and the stalemate window."""
        ax = abs(bx)
        if self._area_front_x <= ax <= self._goal_line_x and abs(by) <= self._area_half_width:
            area = 1 if bx > 0.0 else -1
        else:
            area = 0
        if area != self._ball_area:
            self._ball_area, self._ball_area_since_s = area, t
        anchor = self._anchor
        if anchor is None:
            self._anchor, self._anchor_t_s = (bx, by), t
        else:
            dx, dy = bx - anchor[0], by - anchor[1]
            if dx * dx + dy * dy > self._stalemate_radius_sq:
                self._anchor, self._anchor_t_s = (bx, by), t
        return area

    def _judge_play(
        self, snapshot: Snapshot, t: float, area: int, bx: float, by: float
    ) -> Decision | None:
        """Laws 3 to 6, once the grace after a restart is over; ``area``: the ball's goal area."""
        keeper_due = area != 0 and self._keeper_rule
        keeper_due = keeper_due and t - self._ball_area_since_s >= self._keeper_due_s
        home_own = away_own = 0
        if self._scan_areas or keeper_due:
            home_own, away_own, home_opp, away_opp = self._count_in_areas(snapshot)
            counts = (home_own, away_own, home_opp, away_opp)
            if self._timed_areas:
                counts = self._timed_crowding(t, area, counts)
            decision = self._crowded_areas(t, *counts)
            if decision is not None:
                return decision
        if self._max_defenders or self._max_attackers:
            decision = self._crowded_penalty_area(snapshot, t, bx, by)
            if decision is not None:
                return decision
        decision = self._stalemate(t, area, bx, by, snapshot)
        if decision is not None or not keeper_due:
            return decision
        # 6. goalkeeper not clearing the ball
        defender = self.defending_team(area)
        if (home_own if defender == HOME else away_own) >= 1:
            return self._penalty(t, other_team(defender), "goalkeeper_not_clearing")
        return None

    def _crowded_areas(
        self, t: float, home_own: int, away_own: int, home_opp: int, away_opp: int
    ) -> Decision | None:
        """3. penalty kick, 4. goal kick: more than one robot of a team in a goal area."""
        if self.rules.penalty_kick:
            if home_own > 1:
                return self._penalty(t, AWAY, "defenders_in_goal_area")
            if away_own > 1:
                return self._penalty(t, HOME, "defenders_in_goal_area")
        if self.rules.goal_kick:
            if home_opp > 1:
                return self._goal_kick(t, AWAY, "attackers_in_goal_area")
            if away_opp > 1:
                return self._goal_kick(t, HOME, "attackers_in_goal_area")
        return None

    def _crowded_penalty_area(
        self, snapshot: Snapshot, t: float, bx: float, by: float
    ) -> Decision | None:
        """3b, 4b: too many robots of a team in the penalty area the ball is in."""
        front, half_width = self._big_front_x, self._big_half_width
        if not (abs(bx) >= front and abs(by) <= half_width):
            self._penalty_area_since_s.clear()
            return None
        side = 1 if bx > 0.0 else -1
        defender = self.defending_team(side)
        own = opp = 0
        for rid, (x, y) in zip(
            snapshot.robot_ids, snapshot.robot_pose[:, :2].tolist(), strict=True
        ):
            if x * side >= front and abs(y) <= half_width:
                if team_of(rid) == defender:
                    own += 1
                else:
                    opp += 1
        if self._held(
            ("defenders", side), bool(self._max_defenders) and own > self._max_defenders, t
        ):
            return self._penalty(t, other_team(defender), "defenders_in_penalty_area")
        if self._held(
            ("attackers", side), bool(self._max_attackers) and opp > self._max_attackers, t
        ):
            return self._goal_kick(t, defender, "attackers_in_penalty_area")
        return None

    def _held(self, key: tuple[str, int], crowded: bool, t: float) -> bool:
        """Whether the penalty-area crowding ``key`` has held for ``rules.area_foul_delay_s``
        without a break (at once when the delay is 0)."""
        delay = self.rules.area_foul_delay_s
        if not crowded:
            self._penalty_area_since_s.pop(key, None)
            return False
        if delay <= 0.0:
            return True
        since = self._penalty_area_since_s.setdefault(key, t)
        return t - since >= delay - TIME_TOLERANCE_S

    def _timed_crowding(
        self, t: float, area: int, counts: tuple[int, int, int, int]
    ) -> tuple[int, int, int, int]:
        """The counts of laws 3 and 4 with each crowding (more than one robot) that is not due
        yet as one robot: it needs the ball in that area (``rules.area_fouls_need_ball``) and
        to have held for ``rules.area_foul_delay_s``. (One robot still counts: law 6 asks
        whether the defenders have a goalkeeper.)"""
        rules, home_side = self.rules, self.home_side
        # the goal area each count is about: home's own, away's own, away's, home's
        sides = (home_side, -home_side, -home_side, home_side)
        out = []
        for k, (count, side) in enumerate(zip(counts, sides, strict=True)):
            if count <= 1 or (rules.area_fouls_need_ball and area != side):
                self._area_since_s.pop(k, None)
                out.append(min(count, 1))
                continue
            since = self._area_since_s.setdefault(k, t)
            due = t - since >= rules.area_foul_delay_s - TIME_TOLERANCE_S
            out.append(count if due else 1)
        return out[0], out[1], out[2], out[3]

    def _disputed(self, snapshot: Snapshot, bx: float, by: float) -> bool:
        """A robot of each team within DISPUTE_ROBOT_SIZES robot sizes of the ball."""
        reach = DISPUTE_ROBOT_SIZES * self.robot_size
        near = set()
        for rid, (x, y, _) in zip(snapshot.robot_ids, snapshot.robot_pose.tolist(), strict=True):
            if math.hypot(x - bx, y - by) <= reach:
                near.add(team_of(rid))
        return len(near) == 2

    def _stalemate(
        self, t: float, area: int, bx: float, by: float, snapshot: Snapshot
    ) -> Decision | None:
        """5. stalemate: goal kick when the ball is in a goal area (or a penalty kick, see
        ``rules.stalemate_in_goal_area``), else free ball."""
        if t - self._anchor_t_s < self._stalemate_due_s:
            return None
        if (
            area
            and self.rules.stalemate_in_goal_area == "penalty"
            and self.rules.penalty_kick
            and not self._disputed(snapshot, bx, by)
        ):
            return self._penalty(t, self.attacking_team(area), "stalemate")
        if area and self.rules.goal_kick:
            return self._goal_kick(t, self.defending_team(area), "stalemate")
        if not area and self.rules.free_ball:
            return self._free_ball(t, self.field.quarter(bx, by))
        return None

    # --- robots in goal areas ---------------------------------------------------------------
    def _count_in_areas(self, snapshot: Snapshot) -> tuple[int, int, int, int]:
        """Robots in their own and in the opponent's goal area: home_own, away_own, home_opp,
        away_opp."""
        ids = snapshot.robot_ids
        if ids is not self._robot_ids and ids != self._robot_ids:
            self._robot_ids = ids
            self._is_home = [team_of(rid) == HOME for rid in ids]
        home_own = away_own = home_opp = away_opp = 0
        home_side = self.home_side
        for is_home, (x, y, theta) in zip(self._is_home, snapshot.robot_pose.tolist(), strict=True):
            side = self.robot_area(x, y, theta)
            if side == 0:
                continue
            if is_home:
                if side == home_side:
                    home_own += 1
                else:
                    home_opp += 1
            elif side == home_side:
                away_opp += 1
            else:
                away_own += 1
        return home_own, away_own, home_opp, away_opp

    def robot_area(self, x: float, y: float, theta: float) -> int:
        """+1/-1 when more than half of the robot at (x, y, theta) is in that goal area, else 0.

        Same answer as ``Field.robot_in_goal_area``, but cheap where it can be: a square that
        crosses no edge of the area is wholly in or out, and one that crosses a single edge has
        more than half inside exactly when its centre is inside (a line through the centre of a
        square halves it). Only a square over a corner of the area is clipped exactly, in plain
        Python (a few µs rather than the tens of the numpy clip).
        """
        ax = abs(x)
        front, back, reach = self._area_front_x, self._goal_line_x, self._robot_reach
        if ax <= front - reach:
            return 0  # the usual case: well in front of both goal areas
        ay, half_width = abs(y), self._area_half_width
        if ay >= half_width + reach or ax >= back + reach:
            return 0
        extent = self._robot_half * (abs(math.cos(theta)) + abs(math.sin(theta)))
        if ax + extent <= front or ax - extent >= back or ay - extent >= half_width:
            return 0
        crossings = 0  # counted with ifs: numpy bools (np.float64 inputs) add up as a logical or
        if ax - extent < front:
            crossings += 1
        if ax + extent > back:
            crossings += 1
        if ay + extent > half_width:
            crossings += 1
        side = 1 if x > 0.0 else -1
        if crossings == 0:
            return side
        if crossings == 1:
            return side if front < ax < back and ay < half_width else 0
        folded = theta if (x > 0.0) == (y > 0.0) else -theta  # one mirror turns the square
        inside = _square_area_in_box(ax, ay, folded, self._robot_half, front, back, half_width)
        return side if inside > 0.5 * self.robot_size * self.robot_size else 0

    # --- decisions --------------------------------------------------------------------------
    def _restart(self, t_s: float, placement: Placement) -> None:
        """Start the grace period and the rule timers from a placed ball."""
        self._grace_until_s = t_s + RESTART_GRACE_S
        self._area_since_s.clear()
        self._penalty_area_since_s.clear()
        self._anchor, self._anchor_t_s = placement.ball, t_s
        self._ball_area, self._ball_area_since_s = self.field.in_goal_area(*placement.ball), t_s

    def _score_detail(self) -> dict[str, int]:
        return dict(self._score)

    def _kickoff(self, t_s: float, team: str, events: list[Event]) -> Decision:
        if self.rules.kickoff:
            placement = self.formations.kickoff(team, self.home_side)
            events.append(Event(t_s, EventKind.KICKOFF, team, {"half": self.clock.half}))
        else:
            placement = Placement({}, CENTRE_SPOT)
        self._restart(t_s, placement)
        return Decision(tuple(events), placement)

    def _goal(self, t_s: float, side: int) -> Decision:
        scorer = self.attacking_team(side)
        self._score[scorer] += 1
        events = [Event(t_s, EventKind.GOAL, scorer, {"side": side, "score": self._score_detail()})]
        if self.clock.half_over(t_s):
            return self._end_of_half(t_s, events)
        return self._kickoff(t_s, other_team(scorer), events)

    def _end_of_half(self, t_s: float, events: list[Event]) -> Decision:
        detail = {"half": self.clock.half, "score": self._score_detail()}
        if self.clock.is_last_half:
            self.match_over = True
            events.append(Event(t_s, EventKind.FULL_TIME, None, detail))
            return Decision(tuple(events), None, match_over=True)
        events.append(Event(t_s, EventKind.HALF_TIME, None, detail))
        self.clock.start_next_half(t_s)
        self.home_side = -self.home_side
        kicking = self.first_kickoff if self.clock.half % 2 else other_team(self.first_kickoff)
        return self._kickoff(t_s, kicking, events)

    def _penalty(self, t_s: float, kicking_team: str, reason: str) -> Decision:
        side = own_side(other_team(kicking_team), self.home_side)
        placement = self.formations.penalty_kick(kicking_team, self.home_side)
        self._restart(t_s, placement)
        event = Event(t_s, EventKind.PENALTY, kicking_team, {"reason": reason, "side": side})
        return Decision((event,), placement)

    def _goal_kick(self, t_s: float, defending_team: str, reason: str) -> Decision:
        side = own_side(defending_team, self.home_side)
        placement = self.formations.goal_kick(defending_team, self.home_side)
        self._restart(t_s, placement)
        event = Event(t_s, EventKind.GOAL_KICK, defending_team, {"reason": reason, "side": side})
        return Decision((event,), placement)

    def _free_ball(self, t_s: float, quarter: tuple[int, int]) -> Decision:
        placement = self.formations.free_ball(quarter, self.home_side)
        self._restart(t_s, placement)
        detail = {"quarter": list(quarter), "mark": list(placement.ball)}
        return Decision((Event(t_s, EventKind.FREE_BALL, None, detail),), placement)


def _square_area_in_box(
    cx: float, cy: float, theta: float, half: float, x0: float, x1: float, y1: float
) -> float:
    """Area (m^2) of the square of half side ``half`` at (cx, cy, theta) inside the box
    x0 <= x <= x1, y <= y1 (Sutherland-Hodgman on tuples): a goal area folded into the quadrant
    x, y > 0, with the square folded with it."""
    c, s = math.cos(theta) * half, math.sin(theta) * half
    pts = [(cx + c - s, cy + s + c), (cx - c - s, cy - s + c)]
    pts += [(cx - c + s, cy - s - c), (cx + c + s, cy + s - c)]
    for axis, bound, below in ((0, x0, False), (0, x1, True), (1, y1, True)):
        out: list[tuple[float, float]] = []
        prev = pts[-1]
        prev_in = prev[axis] <= bound if below else prev[axis] >= bound
        for cur in pts:
            cur_in = cur[axis] <= bound if below else cur[axis] >= bound
            if cur_in != prev_in:
                f = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append((prev[0] + f * (cur[0] - prev[0]), prev[1] + f * (cur[1] - prev[1])))
            if cur_in:
                out.append(cur)
            prev, prev_in = cur, cur_in
        if not out:
            return 0.0
        pts = out
    twice = 0.0
    px, py = pts[-1]
    for qx, qy in pts:
        twice += px * qy - py * qx
        px, py = qx, qy
    return 0.5 * abs(twice)
