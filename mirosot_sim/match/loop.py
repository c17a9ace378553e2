"""The match loop: one camera tick after another, in a fixed order.

Each camera tick (``Match.tick``):

1. the script's commands due now (ball and robot placements act on the world, robot commands
   override the teams' commands from now on);
2. each team decides from the estimate of the last snapshot, in its own frame (own goal at -x):
   its strategy, or for an external team the commands given to ``Match.step``; script commands
   override them robot by robot; the commands are turned into field-frame commands (a
   ``HitBall`` is aimed at the intercept point now);
3. each robot's pilot plans / tracks -> wheel speed set-points;
4. the physics world steps its substeps (wheel speed loops every substep; a goal is latched at
   the first substep in which the ball is wholly inside a goal);
5. the referee reads the new snapshot and decides; the loop applies its placements;
6. the camera observes the new snapshot -> the estimator's filtered estimate, which the teams
   decide from at the next tick;
7. the snapshot goes to the digest, the expectations and the observers (trace, renderer).

Every command that enters (a strategy's ``decide``, ``Match.step``'s, the script's) is checked
where it enters (:func:`~mirosot_sim.strategy.commands.command_problem`): a strategy's bad
command, a ``decide`` that raises or runs over ``strategy.decide_budget_s`` of wall time ends the
match with a :class:`~mirosot_sim.strategy.faults.StrategyError` naming the team, the strategy,
the robot and the tick. ``Match.step`` is the public way to play tick by tick
(docs/stepping.md), ``Match.run`` plays to the end with it. One seed per match feeds a
``numpy.random.SeedSequence``; each subsystem gets its own child generator. Simulated time only:
the wall clock is read for the real-time factor, plan-time metrics and the decide budget, never
by anything that changes the match while it is played.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np

from mirosot_sim.config import Config
from mirosot_sim.errors import quote
from mirosot_sim.field import Field
from mirosot_sim.geometry import TAU
from mirosot_sim.match.arguments import check_commands, check_duration, check_seed
from mirosot_sim.match.budget import DecideBudget, DecideTimeout
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.expectations import SKID_SLIP_MPS, ExpectationTracker
from mirosot_sim.match.formations import Placement as RefereePlacement
from mirosot_sim.match.formations import own_side
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.match.pilot import Pilot, PilotStats, RobotScene
from mirosot_sim.match.referee import Referee
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.match.script import BallAction, PlaceRobot, ScriptCommand, Timeline
from mirosot_sim.physics import World
from mirosot_sim.physics.snapshot import FloatArray, Snapshot
from mirosot_sim.strategy.actions import Striker
from mirosot_sim.strategy.base import RobotView, Strategy, TeamView
from mirosot_sim.strategy.commands import (
    COMMAND_TYPES,
    Command,
    CommandLimits,
    HitBall,
    Hold,
    command_problem,
    mirrored,
)
from mirosot_sim.strategy.faults import StrategyError
from mirosot_sim.strategy.registry import make_strategy
from mirosot_sim.teams import AWAY, BALL_ID, HOME, team_of
from mirosot_sim.vision import Camera, Estimate, Estimator
from mirosot_sim.vision.camera import frozen
from mirosot_sim.vision.estimate import mirrored_ball

TEAMS = (HOME, AWAY)


class Observer(Protocol):
    """Reads snapshots; never changes the match."""

    def on_start(self, match: Match) -> None: ...

    def on_tick(self, match: Match, snapshot: Snapshot) -> None: ...

    def on_end(self, match: Match, result: MatchResult) -> None: ...


class MatchOverError(RuntimeError):
    """``Match.step`` on a match that is over (its duration reached, the referee ended it, a
    strategy raised or it was interrupted): ``Match.reset`` it or make a new one."""


__all__ = ["Match", "MatchOverError", "MatchResult", "Observer", "Step", "StrategyError"]


@dataclass
class MatchResult:
    """What a match produced (the JSON of ``mirosot-sim run --json``)."""

    scenario: str
    seed: int
    score: dict[str, int]
    sim_time_s: float
    wall_time_s: float
    events: list[dict[str, Any]]
    expectations: list[dict[str, Any]]
    metrics: dict[str, Any]
    digest: str
    error: str | None = None

    @property
    def real_time_factor(self) -> float:
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    @property
    def passed(self) -> bool:
        return self.error is None and all(e["passed"] for e in self.expectations)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "score": dict(self.score),
            "sim_time_s": round(self.sim_time_s, 6),
            "wall_time_s": round(self.wall_time_s, 4),
            "real_time_factor": round(self.real_time_factor, 2),
            "events": self.events,
            "expectations": self.expectations,
            "metrics": self.metrics,
            "digest": self.digest,
            "error": self.error,
        }


class Step(NamedTuple):
    """What one ``Match.step`` gives back (field frame, SI units)."""

    snapshot: Snapshot  # the truth after this tick
    estimate: Estimate  # what the teams decide from at the next tick (``Match.view``: per team)
    events: tuple[Event, ...]  # the referee's events of this tick (``Match.events``: all)
    done: bool  # the match is over: its duration reached or the referee ended it
    t_s: float  # simulated time after this tick (s)


class _ViewRows(NamedTuple):
    """One frame's robots of each team (in ``robot_ids`` order) and ball, for the views."""

    home: tuple[RobotView, ...]  # the home team's robots
    away: tuple[RobotView, ...]  # the away team's
    ball_position: np.ndarray  # (2,) m, read-only
    ball_velocity: np.ndarray  # (2,) m/s, read-only


@dataclass
class _Metrics:
    skid_time_s: float = 0.0
    stats: PilotStats = field(default_factory=PilotStats)


class Match:
    """One match of a scenario with one seed: ``step()`` plays one camera tick, ``run()`` plays
    it to the end.

    ``external_teams``: the teams (``"home"``, ``"away"``) whose strategy is not called: their
    commands come from outside, through ``step`` (an agent, a network peer).
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        seed: int | None = None,
        duration_s: float | None = None,
        observers: Iterable[Observer] = (),
        external_teams: Iterable[str] = (),
    ) -> None:
        self.scenario = scenario
        self.config = cfg = scenario.config
        if duration_s is not None:
            duration_s = check_duration(duration_s)
        if seed is not None:
            seed = check_seed(seed)
        self.duration_s = duration_s if duration_s is not None else scenario.match_duration_s
        self.observers = list(observers)
        self.external_teams = frozenset(external_teams)
        unknown = sorted(self.external_teams - set(TEAMS))
        if unknown:
            raise ValueError(f"external teams must be among {TEAMS}, not {unknown}")
        self.field = Field(cfg.field)
        self.robot_ids = scenario.robot_ids
        self._is_home = [team_of(rid) == HOME for rid in self.robot_ids]
        self._team_ids = {t: [r for r in self.robot_ids if team_of(r) == t] for t in TEAMS}
        self._own: dict[str, frozenset[str]] = {t: frozenset(i) for t, i in self._team_ids.items()}
        #: The external teams' robots, by id: the robots ``step`` may command.
        self._external_team: dict[str, str] = {
            rid: team
            for team in TEAMS
            if team in self.external_teams
            for rid in self._team_ids[team]
        }
        self._limits = CommandLimits.of(cfg)
        self._budget = DecideBudget(cfg.strategy.decide_budget_s)
        self._robot_radius = cfg.robot.size_m * math.sqrt(2.0) / 2.0  # r_ob of Eq. (21b)
        self._dt = 1.0 / cfg.physics.camera_rate_hz
        self._n_ticks = round(self.duration_s * cfg.physics.camera_rate_hz)
        self._start(scenario.seed if seed is None else seed)

    # --- set-up -----------------------------------------------------------------------------
    def _start(self, seed: int) -> None:
        """Everything that changes during a match, as at its start with ``seed``."""
        cfg, scenario = self.config, self.scenario
        self.seed = seed
        streams = np.random.SeedSequence(seed).spawn(3)
        vision_rng, home_rng, away_rng = (np.random.default_rng(s) for s in streams)
        self.world = World(cfg, robot_ids=self.robot_ids)
        self.referee = Referee.from_config(cfg)
        self.camera = Camera(cfg.vision, vision_rng)
        self.estimator = Estimator(cfg.vision, self._dt, robot_ids=self.robot_ids)
        #: Why a strategy ended the match, if one did (its traceback is the author's to read).
        self.failure: StrategyError | None = None
        import_dirs = (Path(scenario.source).parent,) if scenario.source else ()
        self.strategies: dict[str, Strategy] = {
            team: make_strategy(
                spec.strategy,
                team,
                spec.params,
                rng,
                import_dirs=import_dirs,
                params_item=spec.params_item,
                params_key=f"teams.{team}.params",
            )
            for (team, spec), rng in zip(scenario.teams.items(), (home_rng, away_rng), strict=True)
            if team not in self.external_teams
        }
        #: The external teams' standing commands, by robot (own frame), as ``step`` gave them.
        self._orders: dict[str, dict[str, Command]] = {t: {} for t in self.external_teams}
        self._metrics = _Metrics()
        self.pilots = {
            rid: Pilot(rid, cfg, self._metrics.stats, self.field) for rid in self.robot_ids
        }
        self._pilot_list = [self.pilots[rid] for rid in self.robot_ids]
        self.timeline = Timeline(scenario.script)
        self.overrides: dict[str, Command] = {}
        self._strikers = {rid: Striker() for rid in self.robot_ids}  # HitBall commands' hits
        self.expect = ExpectationTracker(scenario.expectations, self.robot_ids, cfg.robot.size_m)
        self.events: list[Event] = []
        self.restart: str | None = None
        self.over = False  # the referee ended the match
        self._digest = hashlib.blake2b(digest_size=16)
        self._ticks = 0
        self._wall_s = 0.0  # wall time spent in step()
        self._error: str | None = None
        self._started = self._ended = False  # observers' on_start / on_end called
        self._setup()
        self.snapshot = self.world.snapshot()
        self._see()

    def _setup(self) -> None:
        placement = self.scenario.placement
        if placement:
            for rid in self.robot_ids:
                p = placement[rid]
                self.world.place_robot(rid, p.x, p.y, p.theta, p.vx, p.vy, p.omega)
            ball = placement.get(BALL_ID)
            if ball is not None:
                self.world.place_ball(ball.x, ball.y, ball.vx, ball.vy)
            return
        decision = self.referee.initial_kickoff(0.0)
        self._record(decision.events)
        if decision.placement is not None:
            self._apply_placement(decision.placement)

    def _apply_placement(self, placement: RefereePlacement) -> None:
        for rid, (x, y, theta) in placement.robots.items():
            if rid in self.robot_ids:
                self.world.place_robot(rid, x, y, theta)
        if placement.ball is not None:
            self.world.place_ball(placement.ball[0], placement.ball[1])
        self.estimator.reset()  # a placement is no motion: re-initialise every filter
        for pilot in self.pilots.values():
            pilot.reset()

    def _record(self, events: Iterable[Event]) -> None:
        for e in events:
            self.events.append(e)
            self.restart = str(e.kind)

    def reset(self, seed: int | None = None) -> Step:
        """Start the match again from its beginning, with ``seed`` (None: the same seed as
        before); the same as a new ``Match`` of the scenario with that seed, the same duration,
        observers and external teams (the observers get ``on_start`` again at the next step).
        Returns the start: the first snapshot and estimate, the set-up's events (a kick-off),
        ``done`` for a match with nothing to play."""
        self._start(self.seed if seed is None else check_seed(seed))  # a bad one: not kept
        return Step(self.snapshot, self.estimate, tuple(self.events), self.done, self.snapshot.t_s)

    # --- stepping ---------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        """Whether the match is over: its duration reached, the referee ended it, or a strategy
        raised (``result().error`` says which) or it was interrupted."""
        return self.over or self._error is not None or self._ticks >= self._n_ticks

    def step(self, commands: Mapping[str, Command] | None = None) -> Step:
        """Play one camera tick.

        ``commands``: new commands for robots of the external teams, by robot id, each in its
        team's own frame (own goal at -x), as a strategy's ``decide`` returns them; a robot
        given none keeps its last command (a ``HitBall`` kept is re-aimed every tick). The
        script's commands override them as they override a strategy's. Observers get
        ``on_start`` before the first tick and ``on_end`` when the match is over.

        Raises :class:`MatchOverError` once the match is over, ``ValueError`` / ``TypeError``
        for a command to a robot that is not an external team's or that is not a command, and
        :class:`StrategyError` when a team's strategy raises (the match is then over).
        """
        if self.done:
            raise MatchOverError(
                f"the match is over at t = {self.world.time_s:.3f} s: reset() it or make a new one"
            )
        if commands:
            if commands.__class__ is not dict:
                check_commands(commands)
            self._give(commands)
        elif commands is not None and commands.__class__ is not dict:
            check_commands(commands)
        if not self._started:
            self._begin()
        first_event = len(self.events)
        wall0 = time.perf_counter()
        try:
            snap = self.tick()
        except (StrategyError, KeyboardInterrupt) as exc:
            self._wall_s += time.perf_counter() - wall0
            if isinstance(exc, StrategyError):
                self.failure = exc
            self._end("interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc))
            raise
        self._wall_s += time.perf_counter() - wall0
        done = self.done
        if done:
            self._end(None)
        return Step(snap, self.estimate, tuple(self.events[first_event:]), done, snap.t_s)

    def _give(self, commands: Mapping[str, Command]) -> None:
        """Check the external teams' new commands, then make them their robots' orders."""
        given: list[tuple[str, str, Command]] = []
        external = self._external_team
        for rid, cmd in commands.items():
            team = external.get(rid)
            if team is None:
                raise ValueError(
                    f"{rid!r} is not a robot of an external team; "
                    f"their robots here: {', '.join(external) or 'none'}"
                )
            if cmd.__class__ not in COMMAND_TYPES and not isinstance(cmd, Command):
                raise TypeError(
                    f"the command for {rid} must be one of mirosot_sim.strategy.commands, "
                    f"not {type(cmd).__name__}"
                )
            problem = command_problem(cmd, self._limits)
            if problem is not None:
                raise ValueError(f"the command for {rid} at tick {self._ticks}: {problem}")
            given.append((team, rid, cmd))
        for team, rid, cmd in given:
            self._orders[team][rid] = cmd

    def view(self, team: str) -> TeamView:
        """What ``team`` decides from at the next tick: the current estimate in its own frame
        (own goal at -x), exactly the view its strategy is given (an external team's
        observation)."""
        if team not in TEAMS:
            raise ValueError(f"team must be one of {TEAMS}, not {team!r}")
        return self._view(self.estimate.t_s, self._rows_in(self.frame_of(team)), team)

    def result(self) -> MatchResult:
        """The match's result so far (at the end: its result); ``wall_time_s`` is the time
        spent in ``step``."""
        return self._result(self._wall_s, self._error)

    def _begin(self) -> None:
        self._started = True
        for o in self.observers:
            o.on_start(self)

    def _end(self, error: str | None) -> None:
        """The match is over (``error``: why, if not played out): observers get ``on_end``."""
        if self._ended:
            return
        self._ended = True
        self._error = error
        result = self.result()
        for o in self.observers:
            o.on_end(self, result)

    # --- the tick ---------------------------------------------------------------------------
    def frame_of(self, team: str) -> str:
        """The estimate frame in which ``team``'s own goal is at -x."""
        return HOME if own_side(team, self.referee.home_side) < 0 else AWAY

    def tick(self) -> Snapshot:
        """Advance one camera tick; returns the new snapshot (``step`` is the public way: it
        also keeps the match's end and the observers' start and end)."""
        t = self.world.time_s
        for c in self.timeline.due(t):
            self._script(c)
        commands = self._decide()
        # every robot as an obstacle for the others, from the estimate the teams decided from
        poses, velocities = self._poses, self._velocities
        scene = RobotScene(poses, velocities, self._robot_radius)
        lefts: list[float] = []  # the wheel set-points, robot_ids order: the cheaper array
        rights: list[float] = []
        for row, pilot in enumerate(self._pilot_list):  # rows: robot_ids order
            command = commands.get(pilot.robot_id)
            if command is not None and command is not pilot.command:  # else it keeps its own
                pilot.set_command(command)
            left, right = pilot.drive(t, poses[row], velocities[row], scene, row)
            lefts.append(left)
            rights.append(right)
        self.world.set_wheel_target_lists(lefts, rights)
        goal_side = self.world.step_tick()
        self.restart = None
        snap = self.world.snapshot()
        decision = self.referee.observe(snap, goal_side)
        if decision is not None:
            self._record(decision.events)
            if decision.placement is not None:
                self._apply_placement(decision.placement)
                snap = self.world.snapshot()
            self.over = self.over or decision.match_over
        self.snapshot = snap
        self._see()
        self._observe(snap)
        return snap

    def _see(self) -> None:
        """The camera observes the snapshot; the estimator's estimate is what the teams decide
        from at the next tick (``detections``: the camera's frame, for network vision)."""
        self.detections = self.camera.observe(self.snapshot)
        self.estimate = estimate = self.estimator.update(self.detections)
        # the estimate's robot rows as floats, once: views, obstacles and pilots all read them
        self._poses: list[list[float]] = estimate.robot_pose.tolist()
        self._velocities: list[list[float]] = estimate.robot_velocity.tolist()
        self._rows_of: dict[str, _ViewRows] = {}  # its views' rows by frame, built on first use

    def _script(self, c: ScriptCommand) -> None:
        if isinstance(c.action, BallAction):
            c.action.apply(self.world)
            return
        if isinstance(c.action, PlaceRobot):  # a placement, no order: the robot starts again
            self.world.place_robot(c.target, c.action.x, c.action.y, c.action.heading_rad)
            self.estimator.reset()
            self.pilots[c.target].reset()
            return
        command = c.action.command(self.config.planner.vmax_mps)
        problem = None if command is None else command_problem(command, self._limits)
        if problem is not None:  # the scenario loader checks these: a scenario built in code
            raise ValueError(f"script command for {c.target} at t = {c.t_s:g} s: {problem}")
        if command is None:
            self.overrides.pop(c.target, None)
        else:
            self.overrides[c.target] = command
            if isinstance(command, HitBall):
                self.world.forget_touch()  # the hit is done once this robot touches the ball

    def _decide(self) -> dict[str, Command]:
        """Both teams' commands from the estimate, in the field frame."""
        out: dict[str, Command] = {}
        overrides = self.overrides
        for team in TEAMS:
            ids = self._team_ids[team]
            if not ids:
                continue
            frame = self.frame_of(team)
            view: TeamView | None = None  # an external team's is built only to aim a hit
            if team in self.external_teams:
                decided = dict(self._orders[team])
            else:
                view = self._view(self.estimate.t_s, self._rows_in(frame), team)
                decided = self._decided(team, view)
            away = frame == AWAY
            if overrides:  # script commands are in the field frame
                for rid in ids:
                    if rid in overrides:
                        forced = self._override(rid)
                        decided[rid] = mirrored(forced) if away else forced
            for rid in ids:
                cmd = decided.get(rid)
                if cmd is None:
                    continue
                if isinstance(cmd, HitBall):
                    if view is None:
                        view = self._view(self.estimate.t_s, self._rows_in(frame), team)
                    cmd = self._strikers[rid].resolve(view, view.robot(rid), cmd)
                out[rid] = mirrored(cmd) if away else cmd
        return out

    def _decided(self, team: str, view: TeamView) -> dict[str, Command]:
        """``team``'s strategy's commands this tick (own frame), checked."""
        decide = self.strategies[team].decide
        try:
            decided = self._budget.call(decide, view)
        except DecideTimeout as exc:
            raise self._failure(team, exc, "timeout", str(exc)) from None
        except Exception as exc:  # a user's strategy: report it, do not crash the caller
            raise self._failure(team, exc) from exc
        if decided.__class__ is not dict and not isinstance(decided, Mapping):
            raise self._failure(
                team,
                None,
                "command",
                f"decide returned {type(decided).__name__} {quote(decided)}, "
                "not a mapping of robot id -> command",
            )
        orders = dict(decided)
        own, limits = self._own[team], self._limits
        for rid, cmd in orders.items():
            if rid not in own:
                mine = ", ".join(r for r in self.robot_ids if team_of(r) == team)
                raise self._failure(
                    team, None, "command", f"{quote(rid)} is not one of its robots ({mine})"
                )
            problem = command_problem(cmd, limits)
            if problem is not None:
                raise self._failure(team, None, "command", problem, rid)
        return orders

    def _failure(
        self,
        team: str,
        error: BaseException | None,
        kind: str = "raised",
        detail: str = "",
        robot: str | None = None,
    ) -> StrategyError:
        """The error that ends the match: ``team``'s strategy failed at this tick."""
        return StrategyError(
            team,
            self.scenario.teams[team].strategy,
            error,
            kind=kind,
            detail=detail,
            robot=robot,
            tick=self._ticks,
            t_s=self.world.time_s,
            where=_written_at(self.strategies[team].decide),  # when no frame is the author's
        )

    def _override(self, rid: str) -> Command:
        """The script's command for ``rid`` now (field frame): a scripted hit is done, and the
        robot holds, once it touched the ball while striking it."""
        forced = self.overrides[rid]
        if isinstance(forced, HitBall) and self.world.last_touch == rid:
            if self._strikers[rid].striking:  # struck: the script's hit is done
                forced = self.overrides[rid] = Hold()
            else:  # brushed the ball on the way round it: not the hit yet
                self.world.forget_touch()
        return forced

    def _rows_in(self, frame: str) -> _ViewRows:
        """The estimate's robots and ball in ``frame`` (``home``: the field frame; ``away``: the
        field rotated by pi about the centre, as in ``Estimate.for_team``), split by team (both
        teams read the same estimate); built once per estimate, on first use: both frames at
        once when both teams' strategies read a view, else only the frame asked for."""
        rows = self._rows_of.get(frame)
        if rows is None:
            self._rows_of.update(self._build_rows(TEAMS if not self.external_teams else (frame,)))
            rows = self._rows_of[frame]
        return rows

    def _build_rows(self, frames: tuple[str, ...]) -> dict[str, _ViewRows]:
        """The rows of ``frames``, in one pass over the estimate's robots."""
        new, pi, tau = tuple.__new__, math.pi, TAU  # RobotView(...) without its Python __new__
        in_home, in_away = HOME in frames, AWAY in frames
        home_h: list[RobotView] = []  # home robots in the home frame, ...
        away_h: list[RobotView] = []
        home_a: list[RobotView] = []
        away_a: list[RobotView] = []
        for rid, (x, y, theta), (vx, vy, omega), is_home in zip(
            self.estimate.robot_ids, self._poses, self._velocities, self._is_home, strict=True
        ):
            if in_home:
                (home_h if is_home else away_h).append(
                    new(RobotView, (rid, x, y, theta, vx, vy, omega))
                )
            if in_away:  # geometry.mirrored_robot, inlined (the heading: wrap_angle(theta + pi))
                (home_a if is_home else away_a).append(
                    new(RobotView, (rid, -x, -y, (theta + pi + pi) % tau - pi, -vx, -vy, omega))
                )
        est = self.estimate
        position, velocity = est.ball_position, est.ball_velocity  # read-only as a rule
        if position.flags.writeable or velocity.flags.writeable:
            position, velocity = frozen(position.copy()), frozen(velocity.copy())
        out: dict[str, _ViewRows] = {}
        if in_home:
            out[HOME] = _ViewRows(tuple(home_h), tuple(away_h), position, velocity)
        if in_away:
            out[AWAY] = _ViewRows(tuple(home_a), tuple(away_a), *mirrored_ball(position, velocity))
        return out

    def _view(self, t_s: float, rows: _ViewRows, team: str) -> TeamView:
        goals = self.referee.goals
        if team == HOME:
            own, opponents, other = rows.home, rows.away, AWAY
        else:
            own, opponents, other = rows.away, rows.home, HOME
        return _team_view(  # positional, in field order
            t_s,
            team,
            own,
            opponents,
            rows.ball_position,
            rows.ball_velocity,
            self.field,
            self.config,
            goals(team),
            goals(other),
            self.restart,
        )

    def _observe(self, snap: Snapshot) -> None:
        d = self._digest
        d.update(snap.robot_pose.tobytes())
        d.update(snap.robot_velocity.tobytes())
        d.update(snap.ball_position.tobytes())
        d.update(snap.ball_velocity.tobytes())
        self._ticks += 1
        skid2 = SKID_SLIP_MPS * SKID_SLIP_MPS
        skidding = sum(  # robots with a wheel slipping faster than SKID_SLIP_MPS
            1
            for ll, lt, rl, rt in snap.wheel_slip.reshape(-1, 4).tolist()
            if ll * ll + lt * lt > skid2 or rl * rl + rt * rt > skid2
        )
        self._metrics.skid_time_s += self._dt * skidding
        self.expect.observe(snap)
        for o in self.observers:
            o.on_tick(self, snap)

    # --- the whole match --------------------------------------------------------------------
    def run(self) -> MatchResult:
        """Play to the end (or the first error) with ``step``; observers always get ``on_end``.
        The external teams' robots keep the commands they were given last."""
        if not self._started:
            self._begin()
        try:
            with self._budget.watching():  # a hung decide is interrupted, not waited for
                if not self.done:
                    while not self.step().done:
                        pass
        except StrategyError:
            pass  # step ended the match with the error in its result
        self._end(None)  # when there was nothing to play (step ends a match played out)
        return self.result()

    def overlays(self) -> list[PathOverlay]:
        """The plans robots are following now, for observers to draw (field frame)."""
        out = []
        for pilot in self.pilots.values():
            overlay = pilot.overlay()
            if overlay is not None:
                out.append(overlay)
        return out

    def _result(self, wall_s: float, error: str | None) -> MatchResult:
        score = self.referee.score
        goals = [(e.t_s, e.team or "") for e in self.events if e.kind == EventKind.GOAL]
        stats = self._metrics.stats
        metrics = {
            "planner_calls": stats.plans,
            "avoided_plans": stats.avoided,
            "mean_plan_time_ms": round(1e3 * stats.plan_wall_s / stats.plans, 4)
            if stats.plans
            else 0.0,
            "mean_tracking_error_m": round(stats.tracking_error_sum_m / stats.tracking_samples, 5)
            if stats.tracking_samples
            else 0.0,
            "wheel_skid_time_s": round(self._metrics.skid_time_s, 4),
            "robot_collisions": int(self.world.robot_collisions),
            "ticks": self._ticks,
        }
        return MatchResult(
            scenario=self.scenario.name,
            seed=self.seed,
            score=dict(score),
            sim_time_s=self.world.time_s,
            wall_time_s=wall_s,
            events=[e.to_dict() for e in self.events],
            expectations=self.expect.results(goals, dict(score)),
            metrics=metrics,
            digest=self._digest.hexdigest(),
            error=error,
        )


def _new_team_view(
    t_s: float,
    team: str,
    own: tuple[RobotView, ...],
    opponents: tuple[RobotView, ...],
    ball_position: FloatArray,
    ball_velocity: FloatArray,
    field: Field,
    config: Config,
    score_own: int,
    score_opponent: int,
    restart: str | None,
) -> TeamView:
    """``TeamView(...)`` without its frozen dataclass ``__init__``, which sets each of the 11
    fields with its own ``object.__setattr__`` call (about 12,000 instructions more per view, 1 %
    of a tick): a new instance whose ``__dict__`` gets the fields, which is all that ``__init__``
    does. Used only while these parameters are TeamView's fields, in order (:func:`_team_view`)."""
    view = object.__new__(TeamView)
    view.__dict__.update(
        t_s=t_s,
        team=team,
        own=own,
        opponents=opponents,
        ball_position=ball_position,
        ball_velocity=ball_velocity,
        field=field,
        config=config,
        score_own=score_own,
        score_opponent=score_opponent,
        restart=restart,
    )
    return view


def _team_view_maker() -> Callable[..., TeamView]:
    """:func:`_new_team_view` while it makes what ``TeamView(...)`` makes (the same fields in the
    same order, no ``__post_init__``, no slots), else TeamView itself."""
    names = tuple(f.name for f in fields(TeamView))
    params = _new_team_view.__code__.co_varnames[: _new_team_view.__code__.co_argcount]
    if names != params or hasattr(TeamView, "__post_init__") or "__slots__" in vars(TeamView):
        return TeamView
    return _new_team_view


_team_view = _team_view_maker()


def _written_at(function: Any) -> str:
    """``file.py:line`` where a (bound) function is defined ("" when unknown)."""
    code = getattr(getattr(function, "__func__", function), "__code__", None)
    if code is None:
        return ""
    return f"{Path(code.co_filename).name}:{code.co_firstlineno}"


def run_match(
    scenario: Scenario,
    *,
    seed: int | None = None,
    duration_s: float | None = None,
    observers: Iterable[Observer] = (),
) -> MatchResult:
    """Play a scenario to the end (both teams' strategies) and return its result."""
    return Match(scenario, seed=seed, duration_s=duration_s, observers=observers).run()
