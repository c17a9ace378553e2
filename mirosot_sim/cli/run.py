"""``mirosot-sim run SCENARIO.yaml``: play a scenario and report score, events, expectations.

Exit status: 0 when every expectation passed, 1 when one failed or a strategy failed (raised, gave
a bad command or ran over its time budget: one summary line naming the team, the strategy, the
robot, the tick and the author's ``file:line``, then the author's own frames of the traceback on
stderr), 2 on bad input (one line naming the file, the key and the line; every output path is
checked before the match starts), 130 / 143 / 129 when stopped by SIGINT / SIGTERM / SIGHUP (a
recording is finalised: the video holds what was played; ``--trace`` rows up to the stop).

The text output lists the referee's events with the reason of each restart
(``penalty away: defenders_in_goal_area``, docs/rules.md) and each robot's wheel-skid time.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import TYPE_CHECKING, Any

from mirosot_sim.cli.argtypes import number
from mirosot_sim.errors import InputError

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match, MatchResult
    from mirosot_sim.physics.snapshot import Snapshot
    from mirosot_sim.strategy.faults import StrategyError


def add_config_argument(p: Any) -> None:
    """``--config FILE`` (repeatable): config overrides after the scenario's own."""
    p.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="FILE",
        help="config override file(s), applied after the scenario's own",
    )


def register(sub: Any) -> None:
    p = sub.add_parser("run", help="play a scenario (a scripted match) headless")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    add_config_argument(p)
    add_match_arguments(p)
    p.set_defaults(func=run)


def add_play_arguments(p: argparse.ArgumentParser) -> None:
    """Seed, duration and the result as JSON (``run``, ``serve`` and ``watch``)."""
    p.add_argument(
        "--seed",
        type=number("--seed", whole=True, lo=0),
        help="match seed (default: the scenario's)",
    )
    p.add_argument(
        "--duration",
        type=number("--duration", lo=0.0, lo_open=True),
        metavar="S",
        help="simulated seconds to play",
    )
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")


def add_match_arguments(p: argparse.ArgumentParser) -> None:
    """The options of a played match, shared by ``run`` and ``serve``: seed, duration, the
    result as JSON, the trace, the replay and the video/frames outputs."""
    add_play_arguments(p)
    p.add_argument("--trace", metavar="FILE.csv", help="write t,id,x,y,theta,vx,vy,omega rows")
    p.add_argument(
        "--replay",
        metavar="FILE.html",
        help="write a replay: a self-contained HTML page to scrub the match in a browser "
        "(FILE.json: the recording alone; docs/replays.md)",
    )
    add_video_arguments(p)


def add_video_arguments(p: argparse.ArgumentParser) -> None:
    """Recording options; the ``render`` extra carries them out."""
    p.add_argument("--video", metavar="FILE.mp4", help="record the match to an MP4 (H.264)")
    p.add_argument("--frames", metavar="DIR", help="write numbered PNG frames to DIR")
    p.add_argument(
        "--fps",
        type=number("--fps", whole=True, lo=1),
        default=None,
        help="video frame rate (default 30)",
    )
    from mirosot_sim.render.options import OVERLAYS, overlay_help

    p.add_argument(
        "--overlay",
        metavar="LIST",
        default=None,
        help=f"comma-separated overlays to draw, from {','.join(OVERLAYS)}, or all or none "
        f"(default: all). {overlay_help()}",
    )
    p.add_argument(
        "--size",
        metavar="WxH",
        help="frame size in pixels, both even (the field fits, centred; default 800 wide)",
    )
    p.add_argument(
        "--scale",
        type=number("--scale", lo=0.0, lo_open=True),
        metavar="PX_PER_M",
        help="pixels per metre instead of --size (about 447 for 800 px on the default field)",
    )
    p.add_argument(
        "--crf",
        type=number("--crf", whole=True, lo=0, hi=51),
        metavar="N",
        help="H.264 quality, x264's constant rate factor 0-51: lower is better and bigger "
        "(default 23)",
    )
    p.add_argument(
        "--keyframes",
        type=number("--keyframes", lo=0.0, lo_open=True, hi=2.0),
        metavar="S",
        help="seconds of video between keyframes at the most, up to 2 (default 2: quick seeking)",
    )


def run(args: argparse.Namespace) -> int:
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.strategy.faults import StrategyError

    check_outputs(args)
    scenario = load_scenario(args.scenario, config_overrides=tuple(args.config))
    skid = SkidTally()
    observers: list[Any] = [skid, *output_observers(args)]
    try:
        match = Match(scenario, seed=args.seed, duration_s=args.duration, observers=observers)
    except InputError as exc:
        if not exc.source:
            exc = InputError(exc.message, source=scenario.source, key="teams", line=None)
        raise exc from None
    except StrategyError as exc:  # a constructor (or the module's import) raised
        report_failure(str(exc), exc)
        return 1
    result = match.run()
    if args.json:
        print(json.dumps({**result.to_dict(), "wheel_skid_time_s_by_robot": skid.rounded()}))
    else:
        _print_summary(result, skid)
    if result.error is not None:
        report_failure(result.error, match.failure)
        return 1
    return 0 if result.passed else 1


def output_observers(args: argparse.Namespace) -> list[Any]:
    """The observers that ``--trace``, ``--video`` and ``--frames`` ask for (run and serve)."""
    from mirosot_sim.match.trace import TraceWriter

    observers: list[Any] = []
    if args.trace:
        observers.append(TraceWriter(args.trace))
    if getattr(args, "replay", None):
        from mirosot_sim.render.recording import ReplayWriter

        observers.append(ReplayWriter(args.replay, verbose=not args.json))
    if args.video or args.frames:
        try:
            from mirosot_sim.render.recorder import recorder_from_args
        except ModuleNotFoundError as exc:
            raise InputError(
                f"recording needs the render extra ({exc.name} missing): "
                "pip install 'mirosot-sim[render]'",
                source="<command line>",
                key="--video",
            ) from None
        observers.append(recorder_from_args(args, quiet=args.json))
    return observers


def report_failure(line: str, failure: StrategyError | None) -> None:
    """The one summary line, then the author's own frames (not the simulator's), on stderr."""
    from mirosot_sim.strategy.faults import user_traceback

    print(f"mirosot-sim: error: {line}", file=sys.stderr)
    frames = user_traceback(failure.error) if failure and failure.error else ""
    if frames:
        print("the strategy's own frames (most recent call last):", file=sys.stderr)
        print(frames, file=sys.stderr)


class SkidTally:
    """Each robot's wheel-skid time (s): ticks in which a wheel of it slipped faster than
    ``SKID_SLIP_MPS`` (the match's ``wheel_skid_time_s`` is their sum)."""

    def __init__(self) -> None:
        self.skid_s: dict[str, float] = {}
        self._dt = 0.0
        self.slip_mps = self._limit2 = 0.0

    def on_start(self, match: Match) -> None:
        from mirosot_sim.match.expectations import SKID_SLIP_MPS

        self.skid_s = dict.fromkeys(match.robot_ids, 0.0)
        self._dt = 1.0 / match.config.physics.camera_rate_hz
        self.slip_mps = SKID_SLIP_MPS
        self._limit2 = SKID_SLIP_MPS * SKID_SLIP_MPS

    def on_tick(self, match: Match, snapshot: Snapshot) -> None:
        limit2 = self._limit2
        for rid, (ll, lt, rl, rt) in zip(
            snapshot.robot_ids, snapshot.wheel_slip.reshape(-1, 4).tolist(), strict=True
        ):
            if ll * ll + lt * lt > limit2 or rl * rl + rt * rt > limit2:
                self.skid_s[rid] += self._dt

    def on_end(self, match: Match, result: MatchResult) -> None:
        pass

    def rounded(self) -> dict[str, float]:
        return {rid: round(s, 4) for rid, s in self.skid_s.items()}


def restart_reason(events: list[dict[str, Any]], i: int) -> str:
    """Why the restart ``events[i]`` was given ("" for an event that is no restart): the
    referee's reason, ``stalemate`` for a free ball, and for a kick-off what came before it."""
    e = events[i]
    kind = e["kind"]
    if kind in ("penalty", "goal_kick"):
        return str(e.get("reason", ""))
    if kind == "free_ball":
        return "stalemate"
    if kind == "kickoff":
        before = events[i - 1]["kind"] if i > 0 and events[i - 1]["t"] == e["t"] else ""
        return {"goal": "after_goal", "half_time": "second_half"}.get(before, "start")
    return ""


def check_outputs(args: argparse.Namespace) -> None:
    """Every path the run (or serve) will write, checked before the match: writable, none
    another output or one of its input files (see :mod:`.outputs`)."""
    from mirosot_sim.cli.outputs import Output
    from mirosot_sim.cli.outputs import check_outputs as check

    outputs = [
        Output("--trace", args.trace or ""),
        Output("--replay", getattr(args, "replay", None) or ""),
        Output("--video", getattr(args, "video", None) or ""),
        Output("--frames", getattr(args, "frames", None) or "", directory=True),
    ]
    check(outputs, input_files(args))


def input_files(args: argparse.Namespace) -> list[tuple[str, str]]:
    """The files a run reads, by the option (or argument) naming them."""
    inputs = [("SCENARIO", str(s)) for s in _as_list(getattr(args, "scenario", None))]
    inputs += [("SCENARIO", str(s)) for s in _as_list(getattr(args, "scenarios", None))]
    inputs += [("--config", str(c)) for c in _as_list(getattr(args, "config", None))]
    return inputs


def _as_list(value: Any) -> list[Any]:
    if value is None:
        return []
    return list(value) if isinstance(value, (list, tuple)) else [value]


def _print_summary(result: Any, skid: SkidTally | None = None) -> None:
    s = result.score
    print(f"{result.scenario} (seed {result.seed}): home {s['home']} - {s['away']} away")
    print(
        f"  {result.sim_time_s:.1f} s simulated in {result.wall_time_s:.2f} s "
        f"({result.real_time_factor:.0f}x real time); digest {result.digest}"
    )
    for i, e in enumerate(result.events):
        team = f" {e['team']}" if e.get("team") else ""
        reason = restart_reason(result.events, i)
        print(f"  {e['t']:7.2f} s  {e['kind']}{team}{': ' + reason if reason else ''}")
    for x in result.expectations:
        mark = "PASS" if x["passed"] else "FAIL"
        print(f"  {mark}  {x['name']}: {x['detail']}")
    m = result.metrics
    print(
        f"  plans {m['planner_calls']} (mean {m['mean_plan_time_ms']:.3f} ms), "
        f"tracking error {m['mean_tracking_error_m'] * 100:.2f} cm, "
        f"skid {m['wheel_skid_time_s']:.2f} s, collisions {m['robot_collisions']}"
    )
    if skid is not None and skid.skid_s:
        each = ", ".join(f"{rid} {s:.2f} s" for rid, s in skid.skid_s.items())
        print(f"  wheel skid time per robot (a wheel slipping > {skid.slip_mps:g} m/s): {each}")
