"""Named reward terms of one team, tick by tick, from the truth and the referee's events.

A step's reward is ``sum(weight[name] * term[name])`` over the weighted terms; ``info`` carries
each term's value for the step (unweighted). The default is ``{"goal": 1.0}``. Terms:

- ``goal``: +1 per goal the team scores, -1 per goal it concedes.
- ``ball_progress``: how much closer (m) the ball came to the centre of the goal the team
  attacks during the step (negative when it went back).
- ``ball_approach``: how much closer (m) the team's nearest robot came to the ball.
- ``energy``: minus the mean squared wheel speed, as a fraction of the wheel limit, summed over
  the team's robots and integrated over the step's simulated time (s).
- ``penalties``: -1 per penalty kick awarded against the team.
- ``goal_kicks``: -1 per goal kick awarded to the opponents.
- ``free_balls``: -1 per free ball (a stalemate: neither team moved the ball).

The two distance terms are differences of a potential, which leaves the optimal policy alone
(Ng et al. 1999); across a referee's placement (a restart) they are zero. Truth, field frame,
metres and seconds inside.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence

from mirosot_sim.config import Config
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import team_of

TERMS = (
    "goal",
    "ball_progress",
    "ball_approach",
    "energy",
    "penalties",
    "goal_kicks",
    "free_balls",
)
DEFAULT_WEIGHTS: Mapping[str, float] = {"goal": 1.0}


def check_weights(weights: Mapping[str, float] | None) -> dict[str, float]:
    """The weights with an unknown name or a non-finite weight refused (ValueError)."""
    out = dict(DEFAULT_WEIGHTS if weights is None else weights)
    for name, w in out.items():
        if name not in TERMS:
            raise ValueError(f"reward: unknown reward term {name!r}; terms: {', '.join(TERMS)}")
        if not isinstance(w, numbers.Real) or isinstance(w, bool) or not math.isfinite(w):
            raise ValueError(f"reward: the weight of {name!r} must be a finite number, got {w!r}")
    return {k: float(v) for k, v in out.items()}


class TeamReward:
    """One team's terms over a step of one or more ticks."""

    def __init__(
        self,
        team: str,
        config: Config,
        robot_ids: Sequence[str],
        weights: Mapping[str, float],
    ) -> None:
        self.team = team
        self.weights = dict(weights)
        self._weighted = tuple(self.weights.items())
        self.rows = [i for i, rid in enumerate(robot_ids) if team_of(rid) == team]
        self.half_length = 0.5 * config.field.length_m
        w = config.robot.max_wheel_speed_mps
        self.energy_scale = 0.5 / (w * w * config.physics.camera_rate_hz)  # per tick
        self._progress = "ball_progress" in weights
        self._approach = "ball_approach" in weights and bool(self.rows)
        self._energy = "energy" in weights
        self._ball_goal_m = 0.0
        self._nearest_m = 0.0
        self.terms = dict.fromkeys(TERMS, 0.0)

    def start(self, snapshot: Snapshot, frame_is_home: bool) -> None:
        """Take the potentials of a new state (a reset or a placement)."""
        self._ball_goal_m = self._ball_to_goal(snapshot, frame_is_home)
        self._nearest_m = self._nearest(snapshot)

    def begin_step(self) -> None:
        self.terms = dict.fromkeys(TERMS, 0.0)  # every term zero, in one call

    def tick(
        self, snapshot: Snapshot, events: Iterable[Event], placed: bool, frame_is_home: bool
    ) -> None:
        """Add one tick: its snapshot, its events; ``placed``: the referee placed the robots."""
        terms = self.terms
        for e in events:  # usually none
            kind = e.kind
            if kind == EventKind.GOAL:
                terms["goal"] += 1.0 if e.team == self.team else -1.0
            elif kind == EventKind.PENALTY and e.team != self.team:
                terms["penalties"] -= 1.0
            elif kind == EventKind.GOAL_KICK and e.team != self.team:
                terms["goal_kicks"] -= 1.0
            elif kind == EventKind.FREE_BALL:
                terms["free_balls"] -= 1.0
        if self._progress:
            d = self._ball_to_goal(snapshot, frame_is_home)
            if not placed:
                terms["ball_progress"] += self._ball_goal_m - d
            self._ball_goal_m = d
        if self._approach:
            d = self._nearest(snapshot)
            if not placed:
                terms["ball_approach"] += self._nearest_m - d
            self._nearest_m = d
        if self._energy:
            wheels = snapshot.wheel_speed
            total = 0.0
            for i in self.rows:
                left, right = wheels[i].tolist()
                total += left * left + right * right
            terms["energy"] -= total * self.energy_scale

    def reward(self) -> float:
        terms = self.terms
        if len(self._weighted) == 1:  # the usual case (the default: goals only)
            name, w = self._weighted[0]
            return 0.0 + w * terms[name]  # as the sum below: 0.0 + the one product
        return sum(w * terms[name] for name, w in self._weighted)

    def _ball_to_goal(self, snapshot: Snapshot, frame_is_home: bool) -> float:
        x, y = snapshot.ball_position.tolist()
        goal_x = self.half_length if frame_is_home else -self.half_length  # the attacked goal
        return math.hypot(goal_x - x, y)

    def _nearest(self, snapshot: Snapshot) -> float:
        if not self.rows:
            return 0.0
        bx, by = snapshot.ball_position.tolist()
        pose = snapshot.robot_pose
        return min(math.hypot(pose[i, 0] - bx, pose[i, 1] - by) for i in self.rows)
