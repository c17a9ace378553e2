"""Match benchmark: a full default 3v3 match (two 5-minute halves) played headless.

Prints one JSON object: simulated and wall seconds, the real-time factor and the match's own
figures. ``--stages`` plays the match a second time with every stage of the tick timed (vision,
decision, pilots, drive, physics, snapshot, referee, observers) and adds the microseconds per
tick of each: the timers cost a little, so the headline figure is always the untimed run.
The floor: a full match at >= 50x real time on one core. ``--strikers`` also plays the
default team against the naive ``strikers`` team (``scenarios/vs_strikers.yaml``, same seed and
duration) in the same run and reports its real-time factor and its ratio to the first match's:
a team of the project's own commands must not cost much more than the default team (floor:
``STRIKERS_FLOOR_RATIO``).

``--league`` and ``--robots-per-team`` (and ``--field LxW``, metres) play the scenario in another
league or team size. ``--leagues`` plays, in the same run and for the same duration, the small
league (3 a side), the middle league (5 a side) and ``LARGE_ROBOTS`` a side on a
``LARGE_FIELD_M`` field (the middle league's markings), and reports for each the real-time
factor, its ratio to the small league's (floors: ``MIDDLE_FLOOR_RATIO``, ``LARGE_FLOOR_RATIO``)
and the wall microseconds per robot and camera tick, whose growth with the team size shows
what is worse than linear (the planner's avoidance: every robot's plans test every other robot).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mirosot_sim.bench.stages import StageTimers

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match

FLOOR_REAL_TIME_FACTOR = 50.0
STRIKERS_FLOOR_RATIO = 0.8
SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "kickoff_3v3.yaml"
STRIKERS = SCENARIO.with_name("vs_strikers.yaml")
MIDDLE_FLOOR_RATIO = 0.5
LARGE_FLOOR_RATIO = 0.2
LARGE_ROBOTS = 11
LARGE_FIELD_M = (4.0, 2.8)  # our choice: about the large league's field


def _field(text: str) -> tuple[float, float]:
    try:
        length, width = (float(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LENGTHxWIDTH in metres, got {text!r}") from None
    if not (0.3 <= length <= 20.0 and 0.3 <= width <= 20.0):
        raise argparse.ArgumentTypeError(f"field {text!r} outside 0.3..20 m")
    return length, width


def league_scenario(
    path: str | Path,
    league: str | None = None,
    robots_per_team: int | None = None,
    field_m: tuple[float, float] | None = None,
) -> Any:
    """The scenario at ``path`` in ``league`` with ``robots_per_team`` a side on a field of
    ``field_m`` (length, width; None: keep what the scenario says)."""
    from mirosot_sim.config import load_yaml, merge, parse_yaml
    from mirosot_sim.match.scenario import scenario_from_item

    lines = []
    if league is not None:
        lines.append(f"league: {league}")
    if robots_per_team is not None:
        lines.append(f"robots_per_team: {robots_per_team}")
    if field_m is not None:
        lines.append(f"config: {{field: {{length_m: {field_m[0]}, width_m: {field_m[1]}}}}}")
    item = load_yaml(path)
    if lines:
        item = merge(item, parse_yaml("\n".join(lines), "<bench match>"))
    return scenario_from_item(item)


def timed_run(scenario: Any, seed: int, duration_s: float | None) -> dict[str, Any]:
    """Play ``scenario`` once: its real-time factor and the wall cost per robot and tick."""
    from mirosot_sim.match.loop import Match

    match = Match(scenario, seed=seed, duration_s=duration_s)
    t0 = time.perf_counter()
    result = match.run()
    wall = time.perf_counter() - t0
    ticks = max(result.metrics["ticks"], 1)
    robots = len(match.robot_ids)
    return {
        "league": scenario.config.league,
        "robots_per_team": scenario.config.robots_per_team,
        "field_m": [scenario.config.field.length_m, scenario.config.field.width_m],
        "sim_time_s": round(result.sim_time_s, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(result.sim_time_s / wall, 2),
        "ms_per_camera_tick": round(1e3 * wall / ticks, 4),
        "us_per_robot_tick": round(1e6 * wall / ticks / max(robots, 1), 2),
        "score": result.score,
        "planner_calls": result.metrics["planner_calls"],
    }


def leagues(path: str | Path, seed: int, duration_s: float | None) -> dict[str, Any]:
    """The small league, the middle league and LARGE_ROBOTS a side on LARGE_FIELD_M, one run."""
    runs = {
        "small": timed_run(league_scenario(path, "small", 3), seed, duration_s),
        "middle": timed_run(league_scenario(path, "middle", 5), seed, duration_s),
        "large": timed_run(
            league_scenario(path, "middle", LARGE_ROBOTS, LARGE_FIELD_M), seed, duration_s
        ),
    }
    base = runs["small"]["real_time_factor"]
    for name, floor in (("middle", MIDDLE_FLOOR_RATIO), ("large", LARGE_FLOOR_RATIO)):
        ratio = runs[name]["real_time_factor"] / base
        runs[name]["ratio_to_small"] = round(ratio, 3)
        runs[name]["floor_ratio"] = floor
        runs[name]["meets_floor"] = ratio >= floor
        cost = runs[name]["us_per_robot_tick"] / runs["small"]["us_per_robot_tick"]
        runs[name]["per_robot_cost_to_small"] = round(cost, 3)
    return runs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench match", description=__doc__)
    parser.add_argument("--scenario", default=str(SCENARIO))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--duration", type=float, default=None, help="simulated s (default: full)")
    parser.add_argument("--stages", action="store_true", help="also time each stage of the tick")
    parser.add_argument(
        "--strikers", action="store_true", help="also play default vs strikers, same run"
    )
    parser.add_argument("--league", choices=("small", "middle"), help="play in this league")
    parser.add_argument(
        "--robots-per-team", type=int, choices=range(1, 12), metavar="N", help="1..11 a side"
    )
    parser.add_argument("--field", type=_field, metavar="LxW", help="field length x width (m)")
    parser.add_argument(
        "--leagues",
        action="store_true",
        help=f"also play middle and {LARGE_ROBOTS} a side on a larger field, same run",
    )
    args = parser.parse_args(argv)

    from mirosot_sim.errors import InputError
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario

    try:
        scenario = league_scenario(args.scenario, args.league, args.robots_per_team, args.field)
    except InputError as exc:
        parser.error(str(exc))
    match = Match(scenario, seed=args.seed, duration_s=args.duration)
    t0 = time.perf_counter()
    result = match.run()
    wall = time.perf_counter() - t0
    out: dict[str, Any] = {
        "benchmark": "match",
        "scenario": result.scenario,
        "seed": result.seed,
        "sim_time_s": round(result.sim_time_s, 3),
        "wall_time_s": round(wall, 3),
        "real_time_factor": round(result.sim_time_s / wall, 2),
        "ms_per_camera_tick": round(1e3 * wall / max(result.metrics["ticks"], 1), 4),
        "us_per_robot_tick": round(
            1e6 * wall / max(result.metrics["ticks"], 1) / max(len(match.robot_ids), 1), 2
        ),
        "league": scenario.config.league,
        "robots_per_team": scenario.config.robots_per_team,
        "score": result.score,
        "goals": sum(1 for e in result.events if e["kind"] == "goal"),
        "events": len(result.events),
        "metrics": result.metrics,
        "floor_real_time_factor": FLOOR_REAL_TIME_FACTOR,
        "meets_floor": result.sim_time_s / wall >= FLOOR_REAL_TIME_FACTOR,
        "python": platform.python_version(),
    }
    if args.strikers:
        versus = Match(load_scenario(STRIKERS), seed=args.seed, duration_s=result.sim_time_s)
        t0 = time.perf_counter()
        versus_result = versus.run()
        versus_rtf = versus_result.sim_time_s / (time.perf_counter() - t0)
        ratio = versus_rtf / (result.sim_time_s / wall)
        out["strikers"] = {
            "real_time_factor": round(versus_rtf, 2),
            "ratio_to_first": round(ratio, 3),
            "score": versus_result.score,
            "floor_ratio": STRIKERS_FLOOR_RATIO,
            "meets_floor": ratio >= STRIKERS_FLOOR_RATIO,
        }
    if args.leagues:
        out["leagues"] = leagues(args.scenario, args.seed, result.sim_time_s)
    if args.stages:
        timed_match = Match(scenario, seed=args.seed, duration_s=args.duration)
        out["stages_us_per_tick"] = stages(timed_match)
    print(json.dumps(out))
    return 0


def stages(match: Match) -> dict[str, float]:
    """Play ``match`` with each stage of ``Match.tick`` timed: microseconds per camera tick
    (``other``: the loop itself and whatever no stage covers)."""
    timers = StageTimers()
    timers.install(match)
    t0 = time.perf_counter()
    result = match.run()
    return timers.per_tick(time.perf_counter() - t0, result.metrics["ticks"])
