"""``mirosot-sim watch SCENARIO.yaml``: a match in a live window, paced at real time x --speed.

The match is the one ``run`` plays with the same options (seed, duration, config files); the
window (:mod:`mirosot_sim.render.window`) draws it as the video does. Keys: space pause, right
arrow one tick, shift+right one second, +/- speed, o overlays, h HUD, r restart, n next seed,
s PNG, Esc quit; click a robot for its command, plan and pilot state; drag the ball or a robot
while paused to place it. At the end (or Esc) the result so far is printed as ``run`` prints it,
then the ``script:`` lines that reproduce the placements, and the pace on stderr. Exit status as
``run``; 2 without a display (``no display: use --video or --replay``).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mirosot_sim.cli.argtypes import number
from mirosot_sim.cli.run import add_config_argument, add_play_arguments
from mirosot_sim.errors import InputError


def register(sub: Any) -> None:
    p = sub.add_parser("watch", help="watch a match in a live window: pause, step, place the ball")
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    add_config_argument(p)
    add_play_arguments(p)
    add_window_arguments(p)
    p.set_defaults(func=run)


def add_window_arguments(p: argparse.ArgumentParser) -> None:
    """The window's options, shared by ``watch`` and ``replay``."""
    from mirosot_sim.render.options import OVERLAYS

    p.add_argument(
        "--speed",
        type=number("--speed", lo=0.0, lo_open=True, hi=64.0),
        default=1.0,
        help="times real time (default 1; +/- in the window)",
    )
    p.add_argument("--paused", action="store_true", help="open paused (space plays)")
    p.add_argument("--stay", action="store_true", help="keep the window open at the end")
    p.add_argument(
        "--overlay",
        metavar="LIST",
        default=None,
        help=f"overlays, from {','.join(OVERLAYS)}, or all or none (default all; o cycles)",
    )
    p.add_argument("--size", metavar="WxH", help="window size in pixels (the field fits, centred)")
    p.add_argument(
        "--scale",
        type=number("--scale", lo=0.0, lo_open=True),
        metavar="PX_PER_M",
        help="pixels per metre instead of --size",
    )


def window_options(args: argparse.Namespace) -> Any:
    from mirosot_sim.render.options import RenderOptions, parse_overlays, parse_size

    if args.size and args.scale:
        raise InputError("give --size or --scale, not both", source="<command line>", key="--size")
    return RenderOptions(
        overlays=parse_overlays(args.overlay),
        px_per_m=float(args.scale) if args.scale else None,
        size=parse_size(args.size) if args.size else None,
    )


def play_in_window(source: Any, options: Any, args: argparse.Namespace, title: str) -> Any:
    """Open the window on ``source`` with ``--speed``, ``--paused``, ``--stay``, play it until
    it ends or the user quits, close it; returns the Window (its placements and pace)."""
    from mirosot_sim.render.window import Window

    window = Window(
        source, options, speed=args.speed, paused=args.paused, stay=args.stay, title=title
    )
    try:
        window.run()
    finally:
        window.close()
    return window


def run(args: argparse.Namespace) -> int:
    from mirosot_sim.cli.run import _print_summary, report_failure
    from mirosot_sim.match.loop import Match
    from mirosot_sim.match.scenario import load_scenario
    from mirosot_sim.render import backend
    from mirosot_sim.render.window import need_display
    from mirosot_sim.strategy.faults import StrategyError

    options = window_options(args)
    need_display()
    backend.pygame("watch")
    scenario = load_scenario(args.scenario, config_overrides=tuple(args.config))

    def make(seed: int | None) -> Match:
        return Match(scenario, seed=seed, duration_s=args.duration)

    from mirosot_sim.render.sources import LiveSource

    try:
        source = LiveSource(make, args.seed)
    except InputError as exc:
        if not exc.source:
            exc = InputError(exc.message, source=scenario.source, key="teams", line=None)
        raise exc from None
    except StrategyError as exc:
        report_failure(str(exc), exc)
        return 1
    window = play_in_window(source, options, args, f"mirosot-sim watch {scenario.name}")
    match = source.match
    result = match.result()
    if args.json:
        print(json.dumps({**result.to_dict(), "placements": window.script_lines}))
    else:
        _print_summary(result)
        if window.script_lines:
            print("placements made in the window, as scenario script lines:")
            print("script:")
            print("\n".join(window.script_lines))
    pace = window.pace()
    print(
        f"mirosot-sim: watched {pace['played_s']:.1f} s of play in {pace['wall_s']:.1f} s "
        f"({pace['pace']:.2f}x real time at x{pace['speed']:g}, {pace['frames_drawn']} frames)",
        file=sys.stderr,
    )
    if match.failure is not None or source.failure is not None:
        failure = match.failure
        report_failure(result.error or str(source.failure), failure)
        return 1
    return 0 if result.passed else 1
