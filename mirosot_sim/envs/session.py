"""One episode engine shared by the Gymnasium and the PettingZoo env: a match whose chosen teams
act from outside, stepped ``frame_skip`` camera ticks at a time, with observations, rewards,
episode ends and ``info``. Neither gymnasium nor pettingzoo is imported here.

Episodes: one match per ``reset(seed)``. A step ends early at a goal when ``end_on_goal``
(terminated), at the match's end (full time or the scenario's duration: terminated), or once
``max_episode_s`` of simulated time have passed (truncated). Simulated seconds, field frame.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import operator
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mirosot_sim.config import default_config
from mirosot_sim.envs import layout as obs_layout
from mirosot_sim.envs.actions import ActionCodec
from mirosot_sim.envs.layout import FieldState
from mirosot_sim.envs.rewards import TeamReward, check_weights
from mirosot_sim.errors import InputError
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.loop import Match
from mirosot_sim.match.scenario import Scenario, TeamSpec, load_scenario
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.commands import Command
from mirosot_sim.strategy.registry import resolve
from mirosot_sim.teams import AWAY, HOME, team_of
from mirosot_sim.vision import Estimate

TEAMS = (HOME, AWAY)
OBSERVATIONS = ("estimate", "truth")
#: Events after which the referee has placed the robots (a restart).
PLACEMENTS = frozenset(
    {EventKind.KICKOFF, EventKind.PENALTY, EventKind.GOAL_KICK, EventKind.FREE_BALL}
)


def kickoff_scenario() -> Scenario:
    """The default: a full match from the referee's kick-off, default teams, default config."""
    return Scenario(
        name="kickoff",
        source="<mirosot_sim.envs>",
        config=default_config(),
        seed=0,
        duration_s=None,
        teams={HOME: TeamSpec("default", "red"), AWAY: TeamSpec("default", "blue")},
        placement={},
    )


def resolve_scenario(
    scenario: Scenario | str | Path | None, opponent: str | None, external: Sequence[str]
) -> Scenario:
    """The scenario to play: a Scenario, a scenario file, or None for :func:`kickoff_scenario`;
    ``opponent`` (a strategy name) replaces the strategy of every team not in ``external``."""
    if scenario is None:
        sc = kickoff_scenario()
    elif isinstance(scenario, Scenario):
        sc = scenario
    else:
        sc = load_scenario(scenario)
    if opponent is not None:
        try:  # an unknown name or module fails here, not at the first reset
            resolve(opponent)
        except InputError as exc:
            raise ValueError(f"opponent: {exc.message}") from None
        teams = dict(sc.teams)
        for team in TEAMS:
            if team not in external:
                teams[team] = dataclasses.replace(teams[team], strategy=opponent)
        sc = dataclasses.replace(sc, teams=teams)
    return sc


@dataclass(frozen=True)
class Options:
    """The options both envs share (validated by :func:`options`)."""

    action: str
    observation: str
    weights: Mapping[str, float]
    frame_skip: int
    end_on_goal: bool
    max_episode_s: float | None


def options(
    action: str = "wheels",
    observation: str = "estimate",
    reward: Mapping[str, float] | None = None,
    frame_skip: int = 1,
    end_on_goal: bool = True,
    max_episode_s: float | None = None,
) -> Options:
    """Check the shared options (ValueError naming the bad one; a whole number may be any
    integer type, numpy's too, and a flag a bool, numpy's too: nothing is taken loosely)."""
    if observation not in OBSERVATIONS:
        raise ValueError(
            f"observation must be one of {', '.join(OBSERVATIONS)}; got {observation!r}"
        )
    if not whole_number(frame_skip) or frame_skip < 1:
        raise ValueError(f"frame_skip must be a whole number >= 1, got {frame_skip!r}")
    if max_episode_s is not None and not (
        _real(max_episode_s) and math.isfinite(max_episode_s) and max_episode_s > 0
    ):
        raise ValueError(f"max_episode_s must be a number > 0 or None, got {max_episode_s!r}")
    if not isinstance(end_on_goal, bool | np.bool_):
        raise ValueError(f"end_on_goal must be True or False, got {end_on_goal!r}")
    if reward is not None and not isinstance(reward, Mapping):
        raise ValueError(
            f"reward must map term names to weights, e.g. {{'goal': 1.0}}; got {reward!r}"
        )
    return Options(
        action,
        observation,
        check_weights(reward),
        int(frame_skip),
        bool(end_on_goal),
        None if max_episode_s is None else float(max_episode_s),
    )


def whole_number(value: object) -> bool:
    """Whether ``value`` is an integer of any type (numpy's too), not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def _real(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


#: ``render_width_px``: the frame's width in pixels, within these (both included).
RENDER_WIDTHS_PX = (32, 8192)


def check_render_width(width_px: object) -> int:
    """``render_width_px`` as an int (ValueError naming it)."""
    lo, hi = RENDER_WIDTHS_PX
    width = operator.index(width_px) if whole_number(width_px) else None  # type: ignore[arg-type]
    if width is None or not lo <= width <= hi:
        raise ValueError(
            f"render_width_px must be a whole number from {lo} to {hi}, got {width_px!r}"
        )
    return width


def tick_commands(
    codecs: Iterable[ActionCodec], given: Mapping[str, Command] | None
) -> Mapping[str, Command] | None:
    """A tick's commands for the acting teams (``codecs``): the ones given, and every kept
    ``velocity`` target shaped again (:meth:`ActionCodec.hold`)."""
    held: dict[str, Command] = {}
    for codec in codecs:
        held.update(codec.hold(given))
    if not held:
        return given
    if given:
        held.update(given)
    return held


def restart_of(events: Sequence[Event]) -> str | None:
    """The kind of the last referee placement among ``events`` (kickoff, free_ball, goal_kick,
    penalty), None when there is none."""
    if not events:
        return None
    return next((str(e.kind) for e in reversed(events) if e.kind in PLACEMENTS), None)


@dataclass
class StepOutcome:
    """What a step of one or more ticks produced."""

    events: list[Event]
    terminated: bool
    truncated: bool


class Session:
    """A match played by ``external`` teams from outside (robots of those teams act)."""

    def __init__(self, scenario: Scenario, external: Sequence[str], opts: Options) -> None:
        for team in external:
            if team not in TEAMS:
                raise ValueError(f"team must be one of {', '.join(TEAMS)}; got {team!r}")
        self.scenario = scenario
        self.config = cfg = scenario.config
        self.external: tuple[str, ...] = tuple(str(t) for t in TEAMS if t in external)
        self.opts = opts
        self.robot_ids = scenario.robot_ids
        self.team_robots: dict[str, list[str]] = {
            t: [r for r in self.robot_ids if team_of(r) == t] for t in TEAMS
        }
        self.codecs: dict[str, ActionCodec] = {
            t: ActionCodec(opts.action, cfg, self.team_robots[t]) for t in self.external
        }
        self.rewards: dict[str, TeamReward] = {
            t: TeamReward(t, cfg, self.robot_ids, opts.weights) for t in self.external
        }
        self.tick_s = 1.0 / cfg.physics.camera_rate_hz
        self.match: Match | None = None
        self.state = FieldState(len(self.robot_ids))
        self.frame_is_home: dict[str, bool] = dict.fromkeys(TEAMS, True)
        self.over = True
        self.last_events: list[Event] = []

    def layout(self, team: str, first: str | None = None) -> obs_layout.Layout:
        return obs_layout.layout(self.config, self.robot_ids, team, first)

    # --- episode ----------------------------------------------------------------------------
    def reset(self, seed: int) -> None:
        if self.match is None:
            self.match = Match(self.scenario, seed=seed, external_teams=self.external)
            start = self.match.events
        else:
            start = list(self.match.reset(seed).events)
        match = self.match
        self.over = False
        self.last_events = list(start)  # the opening kick-off
        for codec in self.codecs.values():
            codec.reset()
        self._frames()
        for team, reward in self.rewards.items():
            reward.begin_step()
            reward.start(match.snapshot, self.frame_is_home[team])
        self._read()

    def step(self, commands: Mapping[str, Command]) -> StepOutcome:
        """Play ``frame_skip`` ticks (fewer when the episode ends), the commands given at the
        first (team frame, by robot id)."""
        match = self.match
        if match is None or self.over:
            raise RuntimeError("the episode is over: call reset() before step()")
        opts = self.opts
        for reward in self.rewards.values():
            reward.begin_step()
        events: list[Event] = []
        terminated = truncated = False
        for tick in range(opts.frame_skip):
            step = match.step(self._commands(commands if tick == 0 else None))
            ticked = step.events
            placed = goal = False
            if ticked:  # usually none
                placed = any(e.kind in PLACEMENTS for e in ticked)
                goal = opts.end_on_goal and any(e.kind == EventKind.GOAL for e in ticked)
                events.extend(ticked)
                self._frames()
                if placed:
                    for codec in self.codecs.values():
                        codec.reset(forget=False)
            for team, reward in self.rewards.items():
                reward.tick(step.snapshot, ticked, placed, self.frame_is_home[team])
            if step.done or goal:
                terminated = True
                break
            limit = opts.max_episode_s
            if limit is not None and step.t_s >= limit - 0.5 * self.tick_s:
                truncated = True
                break
        self.over = terminated or truncated
        self.last_events = events
        self._read()
        return StepOutcome(events, terminated, truncated)

    def _commands(self, given: Mapping[str, Command] | None) -> Mapping[str, Command] | None:
        """A tick's commands: the ones given, and every kept ``velocity`` target shaped again."""
        return tick_commands(self.codecs.values(), given)

    def _frames(self) -> None:
        match = self.match
        assert match is not None
        for team in TEAMS:
            self.frame_is_home[team] = match.frame_of(team) == HOME

    def _read(self) -> None:
        """The state the next observations are cut from: the estimate the teams decide from
        next, or the truth."""
        match = self.match
        assert match is not None
        source: Estimate | Snapshot = (
            match.estimate if self.opts.observation == "estimate" else match.snapshot
        )
        rotated = isinstance(source, Estimate) and source.frame != HOME
        self.state.fill(
            source.ball_position,
            source.ball_velocity,
            source.robot_pose,
            source.robot_velocity,
            rotated,
        )

    # --- info -------------------------------------------------------------------------------
    def info(self, team: str | None) -> dict[str, Any]:
        """Score, this step's events, its last restart (the kind of the referee's last placement:
        kickoff, free_ball, goal_kick, penalty; None), simulated time; a team's reward terms."""
        match = self.match
        assert match is not None
        events = self.last_events
        out: dict[str, Any] = {
            "score": match.referee.score,
            "events": [e.to_dict() for e in events] if events else [],
            "restart": restart_of(events),
            "t_s": match.world.time_s,
        }
        if team is not None and team in self.rewards:
            out["reward_terms"] = dict(self.rewards[team].terms)
        return out

    def observe(self, lay: obs_layout.Layout, team: str) -> np.ndarray:
        return lay.observe(self.state, self.frame_is_home[team])
