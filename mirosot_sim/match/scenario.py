"""Scenario files: a scripted match (or a test situation) described in YAML.

A scenario names the teams and their strategies, places robots and the ball (or lets the referee
place them for the kick-off), scripts commands per robot on a timeline, kicks the ball, overrides
the default config key by key and states expectations that turn the scenario into a regression
test. The schema is documented in ``docs/scenarios.md``; here it is dataclasses read by the config
loader's :func:`~mirosot_sim.config.build` (the script commands' in :mod:`.script`, the
expectations' in :mod:`.expectations`). Field frame, SI units; angles in degrees in the file
(``*_deg``), radians here. Every error names the file, the key path and the line.

A scenario means what it says: every robot's square footprint and the ball lie inside the walls,
no two footprints overlap (nor the ball a footprint), placement speeds are within what the robots
and a hit can reach (:class:`~mirosot_sim.strategy.commands.CommandLimits`), script commands
pass the checks a strategy's commands do and come before the end of the match, every robot id
named is one of the scenario's robots (``home1..homeN``, ``away1..awayN`` for the league's or
the file's ``robots_per_team``), and ``colour`` is one the renderer draws
(:data:`TEAM_COLOURS`), a different one per team.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, make_dataclass
from pathlib import Path
from typing import Any

from mirosot_sim.config import (
    Config,
    Item,
    build,
    config_from_item,
    load_config_item,
    load_yaml,
    merge,
)
from mirosot_sim.config.loader import fail, field_name, unknown, with_league
from mirosot_sim.config.schema import bounded, non_negative, positive
from mirosot_sim.errors import InputError
from mirosot_sim.field import Field, robot_footprint
from mirosot_sim.match.expectations import EXPECTATIONS, Expectation
from mirosot_sim.match.formations import (
    Formations,
    _inside_square,
    _square_point_distance,
    _squares_overlap,
    formation_problems,
)
from mirosot_sim.match.script import (
    BALL_ACTIONS,
    ROBOT_ACTIONS,
    Kick,
    Place,
    PlaceRobot,
    RobotAction,
    ScriptCommand,
)
from mirosot_sim.strategy.commands import CommandLimits, command_problem
from mirosot_sim.teams import AWAY, BALL_ID, HOME, TEAMS, in_order, parse_robot_id
from mirosot_sim.teams import robot_ids as all_robot_ids

#: Team colours a scenario may name: those the renderer draws (``render.style.COLOUR_NAMES``).
TEAM_COLOURS = ("red", "blue", "yellow", "green", "orange", "purple")

#: Keys that mark a YAML file as a scenario rather than a config override.
SCENARIO_MARKERS = ("teams", "placement", "script", "expect", "duration_s", "full_match")


@dataclass(frozen=True, slots=True)
class StartState:
    """Where an object starts: position (m), heading (rad), velocity (m/s, rad/s)."""

    x: float
    y: float
    theta: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    omega: float = 0.0


@dataclass(frozen=True, slots=True)
class TeamSpec:
    """A team: its strategy (registry name or ``package.module:Class``), colour and parameters."""

    strategy: str
    colour: str
    params: Mapping[str, Any] = field(default_factory=dict)
    #: ``params`` as the file gives them (lines kept), for the strategy's ``Params`` dataclass
    params_item: Item | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Scenario:
    """A loaded, validated scenario."""

    name: str
    source: str
    config: Config
    seed: int
    duration_s: float | None  # None: the full match of the rules (halves x half_duration_s)
    teams: Mapping[str, TeamSpec]
    placement: Mapping[str, StartState]  # empty: the referee's kick-off formation
    script: tuple[ScriptCommand, ...] = ()
    expectations: tuple[Expectation, ...] = ()
    description: str = ""
    robot_ids: tuple[str, ...] = all_robot_ids(3)

    @property
    def match_duration_s(self) -> float:
        rules = self.config.rules
        return (
            self.duration_s if self.duration_s is not None else rules.halves * rules.half_duration_s
        )


# --- the file, as the loader reads it ------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ScenarioFile:
    """The top-level keys of a scenario file; the sections are read one by one below."""

    name: str | None = None
    description: str = ""
    seed: int = bounded(0, None, default=0)
    duration_s: float | None = positive(default=None)
    full_match: bool = False
    league: Item | None = None  # the config's keys, read with it
    robots_per_team: Item | None = None
    config: Item | None = None
    teams: Item | None = None
    placement: Item | None = None
    script: Item | None = None
    expect: Item | None = None


@dataclass(frozen=True, slots=True)
class TeamFile:
    """``teams.home`` / ``teams.away`` (or just the strategy's name)."""

    strategy: str = "default"
    colour: str | None = bounded(choices=TEAM_COLOURS, default=None)
    params: Item | None = None


@dataclass(frozen=True, slots=True)
class RobotStartFile:
    """A robot of ``placement``: moving along its heading at ``speed_mps``, or at (vx, vy)."""

    x: float
    y: float
    heading_rad: float = 0.0
    speed_mps: float | None = None
    vx: float | None = None
    vy: float | None = None
    omega_deg_s: float = 0.0

    def __post_init__(self) -> None:
        if self.speed_mps is not None and (self.vx is not None or self.vy is not None):
            raise ValueError("give speed_mps or vx/vy, not both")

    def state(self) -> StartState:
        theta, speed = self.heading_rad, self.speed_mps
        if speed is not None:
            vx, vy = speed * math.cos(theta), speed * math.sin(theta)
        else:
            vx, vy = self.vx or 0.0, self.vy or 0.0
        return StartState(self.x, self.y, theta, vx, vy, math.radians(self.omega_deg_s))


@dataclass(frozen=True, slots=True)
class BallStartFile:
    """The ball of ``placement``."""

    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0

    def state(self) -> StartState:
        return StartState(self.x, self.y, 0.0, self.vx, self.vy)


@dataclass(frozen=True, slots=True)
class ScriptEntryFile:
    """The keys of a script entry that say when and who; the others are the command's."""

    command: str
    t: float = non_negative(default=0.0)
    robot: str | None = None
    ball: bool | None = None


@dataclass(frozen=True, slots=True)
class ExpectationName:
    """The key of an expectation entry beside its kind."""

    name: str | None = None


# sections keyed by team and by robot id, made from those names (their one source)
TeamsFile = make_dataclass(
    "TeamsFile", [(str(team), Item, field(default=None)) for team in TEAMS], frozen=True
)


# --- sections ----------------------------------------------------------------------------------
def _teams(item: Item | None) -> dict[str, TeamSpec]:
    out: dict[str, TeamSpec] = {HOME: TeamSpec("default", "red"), AWAY: TeamSpec("default", "blue")}
    if item is None:
        return out
    section: Any = build(TeamsFile, item, "teams")  # made by make_dataclass: no static type
    for team in TEAMS:
        spec: Item | None = getattr(section, team)
        if spec is not None:
            out[team] = _team(spec, f"teams.{team}", out[team].colour)
    if out[HOME].colour == out[AWAY].colour:
        where = getattr(section, AWAY) or getattr(section, HOME) or item
        raise fail(
            f"both teams are {out[HOME].colour}: give them different colours",
            where,
            f"teams.{AWAY}.colour",
        )
    return out


def _team(spec: Item, key: str, colour: str) -> TeamSpec:
    if isinstance(spec.value, str):  # `home: idle` is short for `home: {strategy: idle}`
        _check_strategy_name(spec.value, spec, key)
        return TeamSpec(spec.value, colour)
    team = build(TeamFile, spec, key)
    params = team.params
    if params is not None and not params.is_mapping():
        raise fail("expected a mapping of strategy parameters", params, f"{key}.params")
    _check_strategy_name(team.strategy, spec.value.get("strategy", spec), f"{key}.strategy")
    return TeamSpec(team.strategy, team.colour or colour, params.plain() if params else {}, params)


def _check_strategy_name(name: str, item: Item, key: str) -> None:
    from mirosot_sim.strategy.registry import STRATEGIES

    if ":" in name:
        module, _, cls = name.partition(":")
        if not module or not cls:
            raise fail(f"expected 'package.module:Class', got {name!r}", item, key)
        return  # imported when the match starts, where an import error is reported
    if name not in STRATEGIES:
        close = difflib.get_close_matches(name, list(STRATEGIES), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise fail(
            f"unknown strategy '{name}'{hint}; built-ins: {', '.join(STRATEGIES)}", item, key
        )


def _placement(item: Item | None, robots_per_team: int) -> dict[str, StartState]:
    """``placement``: the ball and robots ``home1..homeN``, ``away1..awayN`` (N the team size)."""
    if item is None:
        return {}
    if not item.is_mapping():
        raise fail("expected a mapping of robot ids and ball", item, "placement")
    out: dict[str, StartState] = {}
    for name, start in item.value.items():
        key = f"placement.{name}"
        if name == BALL_ID:
            out[name] = build(BallStartFile, start, key).state()
            continue
        check_robot_id(name, robots_per_team, start, key)
        out[name] = build(RobotStartFile, start, key).state()
    return out


def check_robot_id(name: str, robots_per_team: int, item: Item, key: str) -> None:
    """``name`` is a robot of a team of ``robots_per_team``, else the error at ``key``."""
    parsed = parse_robot_id(name)
    if parsed is not None and parsed[1] <= robots_per_team:
        return
    if parsed is not None:
        raise InputError(
            f"robot '{name}' is beyond the team size (robots_per_team = {robots_per_team}: "
            f"{HOME}1..{HOME}{robots_per_team}, {AWAY}1..{AWAY}{robots_per_team})",
            source=item.source,
            key=key,
            line=item.key_line or item.line,
        )
    valid = list(all_robot_ids(robots_per_team))
    if key.startswith("placement"):
        valid.append(BALL_ID)
    raise unknown(name, item, key, valid, what="robot")


class _Checks:
    """What a scenario's placement and script are checked against (from its config)."""

    def __init__(self, config: Config, duration_s: float, robot_ids: tuple[str, ...]) -> None:
        self.config, self.duration_s, self.robot_ids = config, duration_s, robot_ids
        self.field = Field(config.field)
        self.limits = CommandLimits.of(config)
        self.size = config.robot.size_m
        self.radius = config.ball.diameter_m / 2.0
        #: a robot turning on the spot with both wheels at full speed (rad/s)
        self.spin = 2.0 * config.robot.max_wheel_speed_mps / config.robot.wheel_track_m

    def ball(self, x: float, y: float, vx: float, vy: float, item: Item, key: str) -> None:
        """The ball at (x, y) moving at (vx, vy): inside the walls, at a speed a hit can give."""
        if float(self.field.signed_distance([[x, y]])[0]) < self.radius:
            raise fail(
                f"the ball (radius {self.radius:g} m) at ({x:g}, {y:g}) is not inside the walls",
                item,
                key,
            )
        speed, limit = math.hypot(vx, vy), self.limits.ball_speed_mps
        if speed > limit:
            raise fail(
                f"ball speed {speed:g} m/s is more than a robot can give it ({limit:g} m/s: "
                "twice robot.max_wheel_speed_mps)",
                item,
                key,
            )

    def robot(self, name: str, start: StartState, item: Item, key: str) -> None:
        """A robot placed at ``start``: its footprint inside the walls, its speeds reachable."""
        corners = robot_footprint(start.x, start.y, start.theta, self.size)
        if float(self.field.signed_distance(corners).min()) < 0.0 or any(
            _inside_square(v, start.x, start.y, start.theta, self.size) for v in self.field.boundary
        ):
            raise fail(
                f"{name}'s footprint (robot.size_m = {self.size:g} m) at ({start.x:g}, "
                f"{start.y:g}) reaches outside the walls",
                item,
                key,
            )
        speed, limit = math.hypot(start.vx, start.vy), self.limits.speed_mps
        if speed > limit:
            raise fail(
                f"speed {speed:g} m/s is more than robot.max_wheel_speed_mps = {limit:g} m/s",
                item,
                key,
            )
        if abs(start.omega) > self.spin:
            raise fail(
                f"turn rate {math.degrees(start.omega):g} deg/s is more than the wheels give "
                f"({math.degrees(self.spin):g} deg/s: 2 max_wheel_speed_mps / wheel_track_m)",
                item,
                key,
            )

    def placement(self, item: Item | None, placement: Mapping[str, StartState]) -> None:
        """Every placed object on its own and no two overlapping."""
        if item is None:
            return
        squares: dict[str, tuple[StartState, Any]] = {}
        for name, start in placement.items():
            where, key = item.value[name], f"placement.{name}"
            if name == BALL_ID:
                self.ball(start.x, start.y, start.vx, start.vy, where, key)
                continue
            self.robot(name, start, where, key)
            square = robot_footprint(start.x, start.y, start.theta, self.size)
            for other, (_, corners) in squares.items():
                if _squares_overlap(square, corners):
                    raise fail(f"{name}'s footprint overlaps {other}'s", where, key)
            squares[name] = (start, square)
        ball = placement.get(BALL_ID)
        if ball is None:
            return
        for other, (o, _) in squares.items():
            if _square_point_distance(ball.x, ball.y, o.x, o.y, o.theta, self.size) < self.radius:
                raise fail(
                    f"the ball overlaps {other}'s footprint", item.value[BALL_ID], "placement.ball"
                )

    def script(self, command: ScriptCommand, entry: Item, key: str) -> None:
        """A script command: before the end of the match, a command a strategy could give."""
        if command.t_s >= self.duration_s:
            raise fail(
                f"t = {command.t_s:g} s is not before the end of the match "
                f"({self.duration_s:g} s): it would never play",
                entry.value.get("t", entry),
                f"{key}.t",
            )
        action = command.action
        if isinstance(action, PlaceRobot):
            start = StartState(action.x, action.y, action.heading_rad)
            self.robot(command.target, start, entry, key)
        elif isinstance(action, RobotAction):
            cmd = action.command(self.config.planner.vmax_mps)
            problem = None if cmd is None else command_problem(cmd, self.limits)
            if problem is not None:
                raise fail(problem, entry, key)
        elif isinstance(action, Place):
            self.ball(action.x, action.y, action.vx, action.vy, entry, key)
        elif isinstance(action, Kick):
            vx, vy = action.velocity
            speed, limit = math.hypot(vx, vy), self.limits.ball_speed_mps
            if speed > limit:
                raise fail(f"kick speed {speed:g} m/s is more than {limit:g} m/s", entry, key)

    def expectation(self, expectation: Expectation, entry: Item, key: str) -> None:
        """Every robot an expectation names is one of the scenario's."""
        check = expectation.check
        named = [getattr(check, "robot", None), *getattr(check, "robots", ())]
        for rid in named:
            if rid is not None:
                check_robot_id(rid, self.config.robots_per_team, entry, key)
            if rid is not None and rid not in self.robot_ids:
                raise fail(
                    f"robot '{rid}' is not in this scenario (its robots: "
                    f"{', '.join(self.robot_ids)})",
                    entry,
                    key,
                )


def _entries(item: Item | None, key: str, what: str) -> list[tuple[str, Item]]:
    """The entries of a list section with their key paths (``script[0]``, ...)."""
    if item is None:
        return []
    if not isinstance(item.value, list):
        raise fail(f"expected a list of {what}", item, key)
    return [(f"{key}[{i}]", entry) for i, entry in enumerate(item.value)]


def _script(item: Item | None, checks: _Checks) -> tuple[ScriptCommand, ...]:
    out = []
    for key, entry in _entries(item, "script", "timed commands"):
        command = _script_command(entry, key, checks.robot_ids, checks.config.robots_per_team)
        checks.script(command, entry, key)
        out.append(command)
    return tuple(sorted(out, key=lambda c: c.t_s))


def _script_command(
    entry: Item, key: str, robot_ids: tuple[str, ...], robots_per_team: int
) -> ScriptCommand:
    if not entry.is_mapping():
        raise fail("expected a mapping {t, robot|ball, command, ...}", entry, key)
    header_keys = {f.name for f in fields(ScriptEntryFile)}
    values = entry.value
    head = build(
        ScriptEntryFile,
        Item({k: v for k, v in values.items() if k in header_keys}, entry.source, entry.line),
        key,
    )
    if (head.robot is None) == (head.ball is None):
        raise fail("give robot: ID or ball: true (one of them)", entry, key)
    if head.robot is not None:
        check_robot_id(head.robot, robots_per_team, values["robot"], key)
        if head.robot not in robot_ids:
            raise fail(f"robot '{head.robot}' is not in this scenario", values["robot"], key)
        table: Mapping[str, type] = ROBOT_ACTIONS
        target = head.robot
    else:
        if not head.ball:
            raise fail("write 'ball: true' for a ball command", values["ball"], f"{key}.ball")
        table, target = BALL_ACTIONS, BALL_ID
    if head.command not in table:
        raise unknown(head.command, values["command"], f"{key}.command", table, what="command")
    args = Item({k: v for k, v in values.items() if k not in header_keys}, entry.source, entry.line)
    return ScriptCommand(head.t, target, build(table[head.command], args, key), entry.line)


def _expectation(entry: Item, key: str) -> Expectation:
    if not entry.is_mapping() or not entry.value:
        raise fail(f"expected a mapping with one of: {', '.join(EXPECTATIONS)}", entry, key)
    named = [k for k in entry.value if k != "name"]
    if not named:
        raise fail(f"expected one of: {', '.join(EXPECTATIONS)}", entry, key)
    for k in named:
        if k not in EXPECTATIONS:
            raise unknown(k, entry.value[k], f"{key}.{k}", EXPECTATIONS, what="expectation")
    if len(named) > 1:
        extra = named[1]
        raise fail(
            f"one expectation per entry; '{extra}' beside '{named[0]}'",
            entry.value[extra],
            f"{key}.{extra}",
        )
    kind_name = named[0]
    kind = EXPECTATIONS[kind_name]
    body = _expand(entry.value[kind_name], kind.SHORTHAND)
    check = build(kind, body, f"{key}.{kind_name}")
    label = build(
        ExpectationName,
        Item({k: v for k, v in entry.value.items() if k == "name"}, entry.source, entry.line),
        key,
    ).name
    return Expectation(check, label or _describe(kind_name, body, check))


def _expand(body: Item, shorthand: str | None) -> Item:
    """An expectation's arguments: a bare value stands for its ``shorthand`` argument
    (``goal: home`` is ``goal: {team: home}``), nothing for no arguments."""
    if body.value is None:
        return Item({}, body.source, body.line)
    if shorthand is not None and not body.is_mapping():
        return Item({shorthand: body}, body.source, body.line)
    return body


def _describe(kind: str, body: Item, check: object) -> str:
    """A default name: the kind and the arguments the file gives (``*_rad`` in radians)."""
    parts = [f"{field_name(k)}={getattr(check, field_name(k))}" for k in body.value]
    return f"{kind}({', '.join(parts)})"


def _config(top: ScenarioFile, item: Item | None, overrides: tuple[str | Path, ...]) -> Config:
    root = load_config_item()
    if item is not None:
        if not item.is_mapping():
            raise fail("expected a mapping of config overrides", item, "config")
        root = merge(root, item)
    keys = {"league": top.league, "robots_per_team": top.robots_per_team}
    given = {k: v for k, v in keys.items() if v is not None}
    if given:  # the file's top-level league and team size: config keys
        root = merge(root, Item(given, root.source, root.line))
    for path in overrides:
        root = merge(root, load_yaml(path))
    config = config_from_item(root)
    _check_formations(config, with_league(root))
    return config


def _check_formations(config: Config, root: Item) -> None:
    """Every restart's formation fits the field for the team size, else the error at
    ``robots_per_team`` (where the file, the league or the default sets it)."""
    formations = Formations(
        Field(config.field),
        config.robot.size_m,
        config.ball.diameter_m / 2.0,
        config.robots_per_team,
        config.rules.free_ball_distance_m,
    )
    problems = formation_problems(formations)
    if problems:
        n = config.robots_per_team
        raise fail(
            f"{n} robots a side do not fit this field ({config.field.length_m:g} x "
            f"{config.field.width_m:g} m): {problems[0]}",
            root.value["robots_per_team"],
            "robots_per_team",
        )


def _duration(top: ScenarioFile, item: Item) -> float | None:
    """The duration (s) to play; None: the full match of the rules."""
    if top.full_match:
        if top.duration_s is not None:
            raise fail(
                "give duration_s or full_match: true, not both",
                item.value["full_match"],
                "full_match",
            )
        return None
    if top.duration_s is None:
        raise fail("missing key 'duration_s' (or full_match: true)", item, "duration_s")
    return top.duration_s


# --- entry points ------------------------------------------------------------------------------
def is_scenario(item: Item) -> bool:
    """Whether a YAML tree is a scenario (rather than a config override)."""
    return item.is_mapping() and any(k in item.value for k in SCENARIO_MARKERS)


def scenario_from_item(
    item: Item, *, config_overrides: tuple[str | Path, ...] = (), name: str | None = None
) -> Scenario:
    """Validate a scenario tree; ``config_overrides`` are files applied after the scenario's own."""
    top = build(ScenarioFile, item)
    config = _config(top, top.config, config_overrides)
    duration = _duration(top, item)
    placement = _placement(top.placement, config.robots_per_team)
    # a placement that names robots puts only those on the field
    ids = in_order(r for r in placement if r != BALL_ID) or all_robot_ids(config.robots_per_team)
    teams = _teams(top.teams)
    full = config.rules.halves * config.rules.half_duration_s
    checks = _Checks(config, duration if duration is not None else full, ids)
    checks.placement(top.placement, placement)
    expectations = []
    for key, entry in _entries(top.expect, "expect", "expectations"):
        expectation = _expectation(entry, key)
        checks.expectation(expectation, entry, key)
        expectations.append(expectation)
    return Scenario(
        name=name or top.name or Path(item.source).stem,
        source=item.source,
        config=config,
        seed=top.seed,
        duration_s=duration,
        teams=teams,
        placement=placement,
        script=_script(top.script, checks),
        expectations=tuple(expectations),
        description=top.description,
        robot_ids=ids,
    )


def load_scenario(path: str | Path, *, config_overrides: tuple[str | Path, ...] = ()) -> Scenario:
    """Load and validate a scenario file (raises InputError naming file, key and line)."""
    item = load_yaml(path)
    if not is_scenario(item):
        raise InputError(
            f"not a scenario: expected at least one of {', '.join(SCENARIO_MARKERS)}",
            source=str(path),
            line=1,
        )
    return scenario_from_item(item, config_overrides=config_overrides)
