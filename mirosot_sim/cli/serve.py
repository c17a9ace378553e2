"""``mirosot-sim serve SCENARIO.yaml``: play a scenario with remote teams over the network.

A drop-in for FIRASim (vision, wheel commands) and VSSReferee (restarts, placements): see
docs/network.md. Exit status: 0 when the match ended and every expectation passed, 1 when one
failed or a remote team went silent (``--give-up-s``), 2 on bad input (a port in use, a bad
address, a missing ``net`` extra, an output path that cannot be written), 130 / 143 / 129 when
stopped by SIGINT / SIGTERM / SIGHUP (after printing the result so far).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from mirosot_sim.cli.argtypes import number
from mirosot_sim.cli.run import (
    _print_summary,
    add_match_arguments,
    check_outputs,
    output_observers,
)
from mirosot_sim.errors import InputError
from mirosot_sim.net.vision_models import EXACT, VISION_MODELS

TEAMS = ("home", "away")
DEFAULT_VISION = "224.0.0.1:10002"
DEFAULT_REFEREE = "224.5.23.2:10003"
#: ``--speed``'s range: from a frame every 17 s (slow motion) to 1000 times real time.
SPEEDS = (0.001, 1000.0)


def register(sub: Any) -> None:
    p = sub.add_parser(
        "serve", help="play a scenario with remote teams over UDP (FIRASim + VSSReferee protocol)"
    )
    p.add_argument("scenario", metavar="SCENARIO.yaml")
    p.add_argument(
        "--remote",
        type=_teams,
        default=("home",),
        metavar="TEAM[,TEAM]",
        help="teams played over the network: home, away or both (default home)",
    )
    p.add_argument(
        "--config",
        action="append",
        default=[],
        metavar="FILE",
        help="config override file(s), e.g. configs/firasim-vss.yaml",
    )
    add_match_arguments(p)
    p.add_argument(
        "--home-colour",
        choices=("blue", "yellow"),
        default="blue",
        help="the colour the home team plays in (default blue)",
    )
    p.add_argument(
        "--vision",
        default=DEFAULT_VISION,
        metavar="ADDR:PORT",
        help=f"where frames go (default {DEFAULT_VISION}, multicast; or unicast)",
    )
    p.add_argument(
        "--commands",
        type=number("--commands", whole=True, lo=1, hi=65535),
        default=20011,
        metavar="PORT",
        help="port for wheel commands (default 20011)",
    )
    p.add_argument(
        "--referee",
        default=DEFAULT_REFEREE,
        metavar="ADDR:PORT",
        help=f"where referee commands go (default {DEFAULT_REFEREE}, or unicast)",
    )
    p.add_argument(
        "--placement",
        type=number("--placement", whole=True, lo=1, hi=65535),
        default=10004,
        metavar="PORT",
        help="port for team placements, on the referee's address (default 10004)",
    )
    p.add_argument(
        "--lockstep",
        action="store_true",
        help="step one tick when every remote team has sent its commands",
    )
    p.add_argument(
        "--idle-step-s",
        type=number("--idle-step-s", lo=0.0, lo_open=True),
        metavar="S",
        help="lockstep: step anyway after S wall seconds without them",
    )
    p.add_argument(
        "--give-up-s",
        type=number("--give-up-s", lo=0.0, lo_open=True),
        default=30.0,
        metavar="S",
        help="end the run (exit 1) when a remote team is silent this long (default 30)",
    )
    p.add_argument(
        "--speed",
        type=number("--speed", lo=SPEEDS[0], hi=SPEEDS[1]),
        default=1.0,
        metavar="X",
        help=f"real-time pacing: X times real time, {SPEEDS[0]:g} to {SPEEDS[1]:g} (default 1)",
    )
    p.add_argument(
        "--vision-model",
        choices=VISION_MODELS,
        default=EXACT,
        help="what frames show: exact (FIRASim's, the default: every robot and the ball) or "
        "camera (the config's noise, latency and dropouts, velocities estimated)",
    )
    p.add_argument(
        "--truth",
        dest="vision_model",
        action="store_const",
        const=EXACT,
        help="the same as --vision-model exact (the default)",
    )
    p.add_argument(
        "--transition-s",
        type=number("--transition-s", lo=0.0),
        metavar="S",
        help="simulated seconds for placements after a restart (default: the config's "
        "rules.transition_s, 4)",
    )
    p.set_defaults(func=serve)


def _teams(text: str) -> tuple[str, ...]:
    teams = tuple(dict.fromkeys(t.strip() for t in text.split(",")))
    if not teams or any(t not in TEAMS for t in teams):
        raise argparse.ArgumentTypeError(f"--remote takes home, away or home,away, not {text!r}")
    return teams


def serve(args: argparse.Namespace) -> int:
    check_outputs(args)
    try:
        from mirosot_sim.net.run import serve_scenario
    except ModuleNotFoundError as exc:
        if not (exc.name or "").startswith("google"):
            raise
        raise InputError(
            "serve needs the net extra (protobuf missing): pip install 'mirosot-sim[net]'",
            source="<command line>",
        ) from None
    outcome = serve_scenario(args, output_observers(args))
    result = outcome.result
    if args.json:
        print(json.dumps({**result.to_dict(), "network": outcome.network}))
    else:
        _print_summary(result)
        _print_network(outcome.network)
    if outcome.gave_up is not None:
        print(f"mirosot-sim serve: {outcome.gave_up}", file=sys.stderr)
        return 1
    if outcome.interrupted:
        from mirosot_sim.cli.signals import received

        stop = received()
        print(f"mirosot-sim: interrupted ({stop.name})", file=sys.stderr)
        return stop.exit_status
    if result.error is not None:  # a scenario team's strategy raised
        print(f"mirosot-sim: error: {result.error}", file=sys.stderr)
        return 1
    return 0 if result.passed else 1


def _print_network(network: dict[str, Any]) -> None:
    remote = ", ".join(f"{team} ({colour})" for team, colour in network["remote"].items())
    mode = "lockstep" if network["lockstep"] else "real time"
    print(
        f"  network: {remote} remote, {mode}; {network['frames']} frames "
        f"({network['frames_resent']} re-sent), {network['referee_commands']} referee commands"
    )
    ignored = {k: v for k, v in network["ignored"].items() if v}
    if ignored:
        text = ", ".join(f"{k} {v}" for k, v in ignored.items())
        print(f"  ignored input: {network['ignored_total']} ({text})")
    pub = network.get("publication")
    if pub:
        print(
            f"  frame publication: {100 * pub['within_2ms_share']:.1f}% within 2 ms of due, "
            f"median {pub['median_ms']:.3f} ms, max {pub['max_ms']:.3f} ms"
        )
