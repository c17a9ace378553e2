"""The match loop: one camera tick after another, in a fixed order.

Each camera tick (``Match.tick``), in three phases:

before physics, per match:

1. the script's commands due now (ball and robot placements act on the world, robot commands
   override the teams' commands from now on);
2. each team decides from the estimate of the last snapshot, in its own frame (own goal at -x):
   its strategy, or for an external team the commands given to ``Match.step``; script commands
   override them robot by robot; the commands are turned into field-frame commands (a
   ``HitBall`` is aimed at the intercept point now);
3. each robot's pilot plans / tracks -> wheel speed set-points, which go to the world (drive);

physics, once over the batch:

4. the physics world steps its substeps (wheel speed loops every substep; a goal is latched at
   the first substep in which the ball is wholly inside a goal);

after physics:

5. the world's snapshot (over the batch); the referee reads it and decides (per match); the
   loop applies its placements (the snapshot taken again);
6. the camera observes the new snapshot -> the estimator's filtered estimate (both over the
   batch), which the teams decide from at the next tick;
7. per match, the snapshot goes to the digest, the expectations and the observers (trace,
   renderer).

A match is a slot of a :class:`~mirosot_sim.match.batch.MatchBatch`: a single ``Match`` is a
batch of one inside, played by the same phases, and ``MatchBatch`` runs each phase over all its
active slots (its world, camera and estimator are the batch's in its slot), so a match plays bit
for bit the same alone or in a batch.

``Match`` keeps this order and the match's lifecycle (set-up, ``step``, ``reset``, ``run``, the
end and the observers) and applies the script's commands and the referee's decisions. Beside it:
:mod:`~mirosot_sim.match.team` (each team's commands: its strategy within the decide budget or an
external team's orders, the command checks, the frame, the ``HitBall`` resolution),
:mod:`~mirosot_sim.match.views` (the estimate as each team's ``TeamView``) and
:mod:`~mirosot_sim.match.stats` (digest, skid time, plan counts, the ``MatchResult``). Other
packages drive a match through its public methods: :meth:`Match.place`, :meth:`Match.hold` /
:meth:`Match.release`, :meth:`Match.add_event`, :meth:`Match.add_observer` (a
:class:`StageObserver` is told when each stage begins).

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

import math
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np

from mirosot_sim.field import Field
from mirosot_sim.match.arguments import check_commands, check_duration, check_seed
from mirosot_sim.match.budget import DecideBudget
from mirosot_sim.match.events import Event
from mirosot_sim.match.expectations import ExpectationTracker
from mirosot_sim.match.formations import Placement as RefereePlacement
from mirosot_sim.match.formations import own_side
from mirosot_sim.match.overlays import PathOverlay
from mirosot_sim.match.pilot import Pilot, RobotScene
from mirosot_sim.match.referee import Referee
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.match.script import BallAction, PlaceRobot, ScriptCommand, Timeline
from mirosot_sim.match.stats import MatchResult, MatchStats
from mirosot_sim.match.team import TeamController
from mirosot_sim.match.views import ViewBuilder
from mirosot_sim.physics import World
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.base import Strategy, TeamView
from mirosot_sim.strategy.commands import Command, CommandLimits, HitBall, Hold, command_problem
from mirosot_sim.strategy.faults import StrategyError
from mirosot_sim.strategy.registry import make_strategy
from mirosot_sim.teams import AWAY, BALL_ID, HOME, team_of
from mirosot_sim.vision import Camera, Detections, Estimate, Estimator

if TYPE_CHECKING:
    from mirosot_sim.match.batch import MatchBatch

TEAMS = (HOME, AWAY)
#: The stages of ``Match.tick``, in order, that a stage observer is told of as each begins
#: (:class:`StageObserver`); ``end``: the tick is over.
STAGES = (
    "decision",
    "pilots",
    "drive",
    "physics",
    "snapshot",
    "referee",
    "camera",
    "estimator",
    "observers",
    "end",
)
#: What a held robot is commanded (field frame and own frame alike).
HOLD = Hold()
#: The external teams' orders ``step`` accepted, to give: (team, robot id, own-frame command).
Orders = Sequence[tuple[TeamController, str, Command]]
NO_ORDERS: Orders = ()


class Observer(Protocol):
    """Reads snapshots; never changes the match."""

    def on_start(self, match: Match) -> None: ...

    def on_tick(self, match: Match, snapshot: Snapshot) -> None: ...

    def on_end(self, match: Match, result: MatchResult) -> None: ...


class StageObserver(Observer, Protocol):
    """An observer also told when each stage of a tick begins (:data:`STAGES`), as benchmarks
    time them; a match calls ``on_stage`` only on observers that have it. In a batch of more
    than one, a stage begins for every slot stepped together (it spans them all)."""

    def on_stage(self, match: Match, stage: str) -> None: ...


class MatchOverError(RuntimeError):
    """``Match.step`` on a match that is over (its duration reached, the referee ended it, a
    strategy raised or it was interrupted): ``Match.reset`` it or make a new one."""


__all__ = [
    "STAGES",
    "Match",
    "MatchOverError",
    "MatchResult",
    "Observer",
    "StageObserver",
    "Step",
    "StrategyError",
]


class Step(NamedTuple):
    """What one ``Match.step`` gives back (field frame, SI units)."""

    snapshot: Snapshot  # the truth after this tick
    estimate: Estimate  # what the teams decide from at the next tick (``Match.view``: per team)
    events: tuple[Event, ...]  # the referee's events of this tick (``Match.events``: all)
    done: bool  # the match is over: its duration reached or the referee ended it
    t_s: float  # simulated time after this tick (s)


class Match:
    """One match of a scenario with one seed: ``step()`` plays one camera tick, ``run()`` plays
    it to the end.

    ``external_teams``: the teams (``"home"``, ``"away"``) whose strategy is not called: their
    commands come from outside, through ``step`` (an agent, a network peer).

    Built alone, a match is a batch of one (:class:`~mirosot_sim.match.batch.MatchBatch`); a
    match of a larger batch (``MatchBatch.matches``) has the same API, and its ``step`` plays
    its slot alone.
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
        from mirosot_sim.match.batch import MatchBatch  # the batch module imports this one

        first_seed = self._prepare(scenario, seed, duration_s, observers, external_teams)
        self._batch, self._slot = MatchBatch._of_one(self), 0
        self._start(first_seed)

    @classmethod
    def _in_slot(
        cls,
        batch: MatchBatch,
        slot: int,
        scenario: Scenario,
        *,
        seed: int | None = None,
        duration_s: float | None = None,
        observers: Iterable[Observer] = (),
        external_teams: Iterable[str] = (),
    ) -> Match:
        """The match of ``batch``'s slot ``slot`` (``MatchBatch`` builds its matches so): the
        same match as ``Match(scenario, ...)`` with these arguments, its world, camera and
        estimator the batch's in that slot."""
        match = cls.__new__(cls)
        first_seed = match._prepare(scenario, seed, duration_s, observers, external_teams)
        match._batch, match._slot = batch, slot
        match._start(first_seed)
        return match

    def _prepare(
        self,
        scenario: Scenario,
        seed: int | None,
        duration_s: float | None,
        observers: Iterable[Observer],
        external_teams: Iterable[str],
    ) -> int:
        """What stays for the match's life (the arguments checked); returns the first seed."""
        self.scenario = scenario
        self.config = cfg = scenario.config
        if duration_s is not None:
            duration_s = check_duration(duration_s)
        if seed is not None:
            seed = check_seed(seed)
        self.duration_s = duration_s if duration_s is not None else scenario.match_duration_s
        self.observers: list[Observer] = []
        self._staged: list[StageObserver] = []  # the observers told of each stage
        for o in observers:
            self.add_observer(o)
        self.external_teams = frozenset(external_teams)
        unknown = sorted(self.external_teams - set(TEAMS))
        if unknown:
            raise ValueError(f"external teams must be among {TEAMS}, not {unknown}")
        self.field = Field(cfg.field)
        self.robot_ids = scenario.robot_ids
        self._team_ids = {t: [r for r in self.robot_ids if team_of(r) == t] for t in TEAMS}
        self._limits = CommandLimits.of(cfg)
        self._budget = DecideBudget(cfg.strategy.decide_budget_s)
        self._robot_radius = cfg.robot.size_m * math.sqrt(2.0) / 2.0  # r_ob of Eq. (21b)
        self._dt = 1.0 / cfg.physics.camera_rate_hz
        self._n_ticks = round(self.duration_s * cfg.physics.camera_rate_hz)
        return scenario.seed if seed is None else seed

    # --- set-up -----------------------------------------------------------------------------
    def _start(self, seed: int) -> None:
        """Everything that changes during a match, as at its start with ``seed``: the world,
        camera and estimator renewed in the match's slot of its batch."""
        cfg, scenario, batch, slot = self.config, self.scenario, self._batch, self._slot
        self.seed = seed
        streams = np.random.SeedSequence(seed).spawn(3)
        vision_rng, home_rng, away_rng = (np.random.default_rng(s) for s in streams)
        self.world: World = batch.worlds.renew(slot)
        self.referee = Referee.from_config(cfg)
        self.camera: Camera = batch.cameras.renew(slot, vision_rng)
        self.estimator: Estimator = batch.estimators.renew(slot)
        self.views = ViewBuilder(self.field, cfg, self.robot_ids, not self.external_teams)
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
        #: Each team's commands: its strategy's or, for an external team, those ``step`` gave.
        self.teams = {
            team: TeamController(
                team,
                self._team_ids[team],
                self.strategies,
                scenario.teams[team].strategy,
                self._limits,
                self._budget,
            )
            for team in TEAMS
        }
        self.stats = MatchStats(self._dt)
        self.pilots = {
            rid: Pilot(rid, cfg, self.stats.pilots, self.field) for rid in self.robot_ids
        }
        self._pilot_list = [self.pilots[rid] for rid in self.robot_ids]
        self.timeline = Timeline(scenario.script)
        self._overrides: dict[str, Command] = {}  # the script's commands now (field frame)
        self._held: set[str] = set()  # robots held (``hold``) whatever they are commanded
        self.expect = ExpectationTracker(scenario.expectations, self.robot_ids, cfg.robot.size_m)
        self.events: list[Event] = []
        self.restart: str | None = None
        self.over = False  # the referee ended the match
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
        """The referee's placement: its formation's robots that play in this match."""
        robots = {rid: pose for rid, pose in placement.robots.items() if rid in self.pilots}
        self.place(robots, placement.ball)

    def place(
        self,
        robots: Mapping[str, Sequence[float]],
        ball: Sequence[float] | None = None,
    ) -> None:
        """Put ``robots`` at rest at (x, y, theta) and the ball at (x, y) or with a velocity
        (x, y, vx, vy) (field frame; m, rad, m/s): the referee's placements, the network's and
        the envs' all go through here. A placement is no motion: every estimator filter starts
        again and every pilot forgets its plan. ``ValueError`` for a robot not in the match or
        a value that is not finite (nothing is placed then)."""
        unknown = sorted(set(robots) - set(self.pilots))
        if unknown:
            raise ValueError(f"no such robots in this match: {', '.join(unknown)}")
        poses = {rid: tuple(float(v) for v in pose) for rid, pose in robots.items()}
        ball_row = None if ball is None else tuple(float(v) for v in ball)
        if any(len(p) != 3 for p in poses.values()) or len(ball_row or (0, 0)) not in (2, 4):
            raise ValueError("a robot is placed at (x, y, theta), the ball at (x, y[, vx, vy])")
        values = [v for p in poses.values() for v in p] + list(ball_row or ())
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"a placement must be finite: {poses}, ball {ball_row}")
        for rid, (x, y, theta) in poses.items():
            self.world.place_robot(rid, x, y, theta)
        if ball_row is not None:
            self.world.place_ball(*ball_row)
        self.estimator.reset()
        for pilot in self._pilot_list:
            pilot.reset()

    def hold(self, robot_ids: Iterable[str]) -> None:
        """These robots brake to rest and stay there, whatever their team or the script
        commands, until :meth:`release` (the network's transitions between restarts)."""
        ids = set(robot_ids)
        unknown = sorted(ids - set(self.pilots))
        if unknown:
            raise ValueError(f"no such robots in this match: {', '.join(unknown)}")
        self._held |= ids

    def release(self, robot_ids: Iterable[str] | None = None) -> None:
        """Held robots (``None``: every one) follow their commands again."""
        if robot_ids is None:
            self._held.clear()
        else:
            self._held.difference_update(robot_ids)

    @property
    def held(self) -> frozenset[str]:
        """The robots held now."""
        return frozenset(self._held)

    @property
    def scripted(self) -> frozenset[str]:
        """The robots whose command comes from the scenario's script now."""
        return frozenset(self._overrides)

    def add_event(self, event: Event) -> None:
        """Add an event from outside the referee (the network's placements) to the record."""
        self.events.append(event)

    def add_observer(self, observer: Observer) -> None:
        """One more observer (from the next tick; a :class:`StageObserver` is also told of
        each stage); one already added is left as it is."""
        if any(o is observer for o in self.observers):
            return
        self.observers.append(observer)
        if callable(getattr(observer, "on_stage", None)):
            self._staged.append(observer)  # type: ignore[arg-type]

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
        return self.over or self._error is not None or self.stats.ticks >= self._n_ticks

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
        first_event = self._enter(self._accepted(commands))
        wall0 = time.perf_counter()
        try:
            failed = self._batch._tick((self,))
        except KeyboardInterrupt:
            self._interrupted(time.perf_counter() - wall0)
            raise
        self._wall_s += time.perf_counter() - wall0
        if failed:
            self._fail(failed[0][1])
            raise failed[0][1]
        return self._left(first_event)

    # --- the steps of ``step`` (``MatchBatch.step`` takes them for each of its slots) ---------
    def _accepted(self, commands: Mapping[str, Command] | None) -> Orders:
        """``step``'s checks: the match not over and ``commands`` fit to be given (the orders
        to give, which nothing has changed yet), else the error ``step`` raises."""
        if self.done:
            raise MatchOverError(
                f"the match is over at t = {self.world.time_s:.3f} s: reset() it or make a new one"
            )
        if commands:
            if commands.__class__ is not dict:
                check_commands(commands)
            return self._checked(commands)
        if commands is not None and commands.__class__ is not dict:
            check_commands(commands)
        return NO_ORDERS

    def _enter(self, orders: Orders) -> int:
        """Give the accepted orders, tell the observers the match starts if it has not; returns
        where this tick's events begin in :attr:`events`."""
        for team, rid, cmd in orders:
            team.give(rid, cmd)
        if not self._started:
            self._begin()
        return len(self.events)

    def _left(self, first_event: int) -> Step:
        """The step just played (its events from ``first_event``); the end told if it is over."""
        done = self.done
        if done:
            self._end(None)
        snap = self.snapshot
        return Step(snap, self.estimate, tuple(self.events[first_event:]), done, snap.t_s)

    def _fail(self, error: StrategyError) -> None:
        """A strategy failed this tick: the match is over with its error."""
        self.failure = error
        self._end(str(error))

    def _interrupted(self, wall_s: float) -> None:
        """A stop signal inside the tick (``wall_s`` of it this match's): the match is over."""
        self._wall_s += wall_s
        self._end("interrupted")

    def _checked(self, commands: Mapping[str, Command]) -> Orders:
        """The external teams' new commands, checked, as orders to give their robots."""
        given: list[tuple[TeamController, str, Command]] = []
        for rid, cmd in commands.items():
            team = self.teams.get(team_of(rid)) if rid in self.pilots else None
            if team is None or not team.external:
                external = [r for t in self.teams.values() if t.external for r in t.robot_ids]
                raise ValueError(
                    f"{rid!r} is not a robot of an external team; "
                    f"their robots here: {', '.join(external) or 'none'}"
                )
            team.check(rid, cmd, self.stats.ticks)
            given.append((team, rid, cmd))
        return given

    def view(self, team: str) -> TeamView:
        """What ``team`` decides from at the next tick: the current estimate in its own frame
        (own goal at -x), exactly the view its strategy is given (an external team's
        observation)."""
        if team not in TEAMS:
            raise ValueError(f"team must be one of {TEAMS}, not {team!r}")
        return self.views.view(team, self.frame_of(team), self.referee.goals, self.restart)

    def result(self) -> MatchResult:
        """The match's result so far (at the end: its result); ``wall_time_s`` is the time
        spent in ``step``."""
        score = self.referee.score
        goals = [(e.t_s, e.team or "") for e in self.events if e.kind == "goal"]
        return MatchResult(
            scenario=self.scenario.name,
            seed=self.seed,
            score=dict(score),
            sim_time_s=self.world.time_s,
            wall_time_s=self._wall_s,
            events=[e.to_dict() for e in self.events],
            expectations=self.expect.results(goals, dict(score)),
            metrics=self.stats.metrics(self.world.robot_collisions),
            digest=self.stats.digest.hexdigest(),
            error=self._error,
        )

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

    def _stage(self, stage: str) -> None:
        for o in self._staged:
            o.on_stage(self, stage)

    def tick(self) -> Snapshot:
        """Advance one camera tick; returns the new snapshot (``step`` is the public way: it
        also keeps the match's end and the observers' start and end). A strategy's error is
        raised (``step`` ends the match with it)."""
        failed = self._batch._tick((self,))
        if failed:
            raise failed[0][1]
        return self.snapshot

    # --- the tick's phases, each run by the batch over its slots (MatchBatch._tick) ---------
    def _wheel_targets(self, commands: Mapping[str, Command]) -> tuple[list[float], list[float]]:
        """Each robot's pilot given its command, and its wheel set-points (robot_ids order)."""
        t = self.world.time_s
        # every robot as an obstacle for the others, from the estimate the teams decided from
        poses, velocities = self.views.poses, self.views.velocities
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
        return lefts, rights

    def _judge(self, snap: Snapshot, goal_side: int) -> Snapshot:
        """The referee reads the new snapshot and decides; its placements applied (the
        snapshot taken again then). Returns the tick's snapshot."""
        self.restart = None
        decision = self.referee.observe(snap, goal_side)
        if decision is not None:
            self._record(decision.events)
            if decision.placement is not None:
                self._apply_placement(decision.placement)
                snap = self.world.snapshot()
            self.over = self.over or decision.match_over
        self.snapshot = snap
        return snap

    def _see(self) -> None:
        """The camera observes the snapshot, the estimator filters it (at the start; the
        batch's camera and estimator do it at each tick)."""
        detections = self.camera.observe(self.snapshot)
        self._saw(detections, self.estimator.update(detections))

    def _saw(self, detections: Detections, estimate: Estimate) -> None:
        """The camera's frame (``detections``, for network vision) and the estimator's estimate,
        which the teams decide from at the next tick."""
        self.detections = detections
        self.estimate = estimate
        self.views.see(estimate)

    def _observed(self, snap: Snapshot) -> None:
        """The tick's snapshot to the digest, the expectations and the observers."""
        self.stats.observe(snap)
        self.expect.observe(snap)
        for o in self.observers:
            o.on_tick(self, snap)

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
            self._overrides.pop(c.target, None)
        else:
            self._overrides[c.target] = command
            if isinstance(command, HitBall):
                self.world.forget_touch()  # the hit is done once this robot touches the ball

    def _decide(self) -> dict[str, Command]:
        """Both teams' commands from the estimate, in the field frame."""
        out: dict[str, Command] = {}
        forced = self._forced if self._overrides or self._held else None
        views, goals, restart, tick, t_s = (
            self.views,
            self.referee.goals,
            self.restart,
            self.stats.ticks,
            self.world.time_s,
        )
        for team, controller in self.teams.items():
            if not controller.robot_ids:
                continue
            frame = self.frame_of(team)

            def view_of(team: str = team, frame: str = frame) -> TeamView:
                return views.view(team, frame, goals, restart)

            controller.commands(out, view_of, frame == AWAY, forced, tick, t_s)
        return out

    def _forced(self, rid: str) -> Command | None:
        """What overrides ``rid``'s team's command now (field frame): a hold, else the script's
        command, of which a scripted hit is done, and the robot holds, once it touched the ball
        while striking it."""
        if rid in self._held:
            return HOLD
        forced = self._overrides.get(rid)
        if isinstance(forced, HitBall) and self.world.last_touch == rid:
            if self.teams[team_of(rid)].strikers[rid].touched():  # struck: the script's hit is done
                forced = self._overrides[rid] = Hold()
            else:  # brushed the ball on the way round it: not the hit yet
                self.world.forget_touch()
        return forced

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
        except KeyboardInterrupt:  # a stop signal between two ticks: the observers still end
            self._end("interrupted")
            raise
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


def run_match(
    scenario: Scenario,
    *,
    seed: int | None = None,
    duration_s: float | None = None,
    observers: Iterable[Observer] = (),
) -> MatchResult:
    """Play a scenario to the end (both teams' strategies) and return its result."""
    return Match(scenario, seed=seed, duration_s=duration_s, observers=observers).run()
