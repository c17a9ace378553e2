"""Helpers for testing strategies: build a situation in code, play it, check determinism.

Teams use these in their own test suites::

    from mirosot_sim.testing import situation, play, assert_deterministic

    s = situation(robots={"home2": (0.2, 0.0, 0.0)}, ball=(0.4, 0.0),
                  home="mypkg.team:MyTeam", away="idle", duration_s=3.0)
    result = play(s, seed=1)
    assert result.score["home"] == 1
    assert_deterministic(s, seed=1)

Positions in metres, headings in degrees (as in scenario files), field frame.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from mirosot_sim.config import Config, config_from_item, load_config_item, merge, parse_yaml
from mirosot_sim.match.loop import MatchResult, run_match
from mirosot_sim.match.scenario import Scenario, StartState, TeamSpec
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import AWAY, BALL_ID, HOME, in_order, parse_robot_id, robot_ids


def config_with(overrides: str = "") -> Config:
    """The default config overridden by a YAML snippet, e.g. ``"vision: {enabled: false}"``."""
    root = load_config_item()
    if overrides.strip():
        root = merge(root, parse_yaml(overrides, "<overrides>"))
    return config_from_item(root)


def situation(
    robots: Mapping[str, Sequence[float]],
    ball: Sequence[float] = (0.0, 0.0),
    *,
    home: str = "default",
    away: str = "default",
    duration_s: float = 5.0,
    config: Config | None = None,
    seed: int = 0,
    params: Mapping[str, Mapping[str, Any]] | None = None,
    name: str = "situation",
) -> Scenario:
    """A scenario placed by hand: ``robots`` maps ids to (x, y, heading_deg[, speed_mps]) and
    ``ball`` is (x, y[, vx, vy]). Only the robots named are on the field."""
    placement: dict[str, StartState] = {}
    config = config or config_with()
    valid = robot_ids(config.robots_per_team)
    for rid, spec in robots.items():
        if rid not in valid:
            raise ValueError(f"unknown robot id {rid!r}; ids are {', '.join(valid)}")
        x, y, heading = float(spec[0]), float(spec[1]), math.radians(float(spec[2]))
        speed = float(spec[3]) if len(spec) > 3 else 0.0
        placement[rid] = StartState(
            x, y, heading, speed * math.cos(heading), speed * math.sin(heading)
        )
    bx, by = float(ball[0]), float(ball[1])
    bvx, bvy = (float(ball[2]), float(ball[3])) if len(ball) > 3 else (0.0, 0.0)
    placement[BALL_ID] = StartState(bx, by, 0.0, bvx, bvy)
    params = params or {}
    return Scenario(
        name=name,
        source="<code>",
        config=config,
        seed=seed,
        duration_s=duration_s,
        teams={
            "home": TeamSpec(home, "red", dict(params.get("home", {}))),
            "away": TeamSpec(away, "blue", dict(params.get("away", {}))),
        },
        placement=placement,
        robot_ids=in_order(r for r in placement if r != BALL_ID),
    )


def snapshot(
    poses: Mapping[str, Sequence[float]],
    ball: Sequence[float] = (0.0, 0.0),
    t_s: float = 0.0,
    ball_velocity: Sequence[float] = (0.0, 0.0),
) -> Snapshot:
    """A hand-placed snapshot of the truth (for referee, renderer and observer tests): ``poses``
    maps robot ids (kept in snapshot order) to (x, y, theta_rad); everything at rest."""
    ids = in_order(poses)
    n = len(ids)
    return Snapshot(
        t_s=t_s,
        robot_ids=ids,
        robot_pose=np.array([poses[r] for r in ids], dtype=float).reshape(n, 3),
        robot_velocity=np.zeros((n, 3)),
        wheel_speed=np.zeros((n, 2)),
        wheel_slip=np.zeros((n, 2, 2)),
        wheel_force_xy=np.zeros((n, 2, 2)),
        ball_position=np.array(ball, dtype=float),
        ball_velocity=np.array(ball_velocity, dtype=float),
    )


def play(
    scenario: Scenario, seed: int | None = None, duration_s: float | None = None
) -> MatchResult:
    """Play a scenario headless and return its result."""
    return run_match(scenario, seed=seed, duration_s=duration_s)


def assert_deterministic(scenario: Scenario, seed: int = 0, runs: int = 2) -> str:
    """Play the scenario ``runs`` times with one seed; the digests must be identical."""
    digests = {play(scenario, seed).digest for _ in range(runs)}
    if len(digests) != 1:
        raise AssertionError(f"{scenario.name} seed {seed}: {len(digests)} different digests")
    return digests.pop()


def mirrored(scenario: Scenario) -> Scenario:
    """The same situation seen from the other end: every placement rotated by pi about the
    centre, home and away swapped (home1 <-> away1, ...), strategies and parameters swapped."""
    placement = {}
    for rid, p in scenario.placement.items():
        parsed = parse_robot_id(rid)
        new = rid if parsed is None else f"{AWAY if parsed[0] == HOME else HOME}{parsed[1]}"
        placement[new] = StartState(-p.x, -p.y, p.theta + math.pi, -p.vx, -p.vy, p.omega)
    teams = {
        "home": replace(scenario.teams["away"], colour=scenario.teams["home"].colour),
        "away": replace(scenario.teams["home"], colour=scenario.teams["away"].colour),
    }
    return replace(
        scenario,
        name=f"{scenario.name} (mirrored)",
        placement=placement,
        teams=teams,
        robot_ids=in_order(r for r in placement if r != BALL_ID),
        script=tuple(),
    )
