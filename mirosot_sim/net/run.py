"""Serve a scenario: from command-line arguments (or plain values) to a finished match.

:func:`serve` is the programmatic entry (the tests and the benchmark call it in a thread);
:func:`serve_scenario` reads the ``mirosot-sim serve`` arguments and calls it.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Iterable
from typing import Any

from mirosot_sim.errors import InputError
from mirosot_sim.match.scenario import Scenario, load_scenario
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.endpoints import Endpoints, StreamAddresses
from mirosot_sim.net.rejections import Rejections
from mirosot_sim.net.server import ServeOptions, ServeOutcome, Server
from mirosot_sim.net.session import MatchSession
from mirosot_sim.net.sockets import parse_address


def serve(
    scenario: Scenario,
    options: ServeOptions,
    addresses: StreamAddresses,
    *,
    seed: int | None = None,
    duration_s: float | None = None,
    observers: Iterable[Any] = (),
    rejections: Rejections | None = None,
) -> ServeOutcome:
    """Play ``scenario`` with ``options.remote`` over the network until it ends."""
    missing = [t for t in options.remote if t not in scenario.teams]
    if missing:
        raise InputError(f"the scenario has no {' or '.join(missing)} team", source="--remote")
    session = MatchSession(
        in_wire_colours(scenario, options.colours),
        external=options.remote,
        seed=seed,
        duration_s=duration_s,
        observers=observers,
    )
    with Endpoints(addresses) as endpoints:
        return Server(session, options, endpoints, rejections).run()


def in_wire_colours(scenario: Scenario, colours: Colours) -> Scenario:
    """``scenario`` with each team in the colour it plays on the wire (blue or yellow): what
    the video and the heads-up strip draw, so they match what the teams' software sees."""
    teams = {
        team: dataclasses.replace(spec, colour=colours.colour_of(team))
        for team, spec in scenario.teams.items()
    }
    return dataclasses.replace(scenario, teams=teams)


def addresses_from_args(args: argparse.Namespace) -> StreamAddresses:
    """The four streams of the ``serve`` options (InputError naming a bad one)."""
    try:
        return StreamAddresses(
            vision=parse_address(args.vision, "--vision"),
            referee=parse_address(args.referee, "--referee"),
            commands_port=int(args.commands),
            placement_port=int(args.placement),
        )
    except ValueError as exc:
        raise InputError(str(exc), source="<command line>") from None


def serve_scenario(args: argparse.Namespace, observers: Iterable[Any]) -> ServeOutcome:
    """``mirosot-sim serve``: the scenario and options of ``args``."""
    addresses = addresses_from_args(args)
    scenario = load_scenario(args.scenario, config_overrides=tuple(args.config))
    options = ServeOptions(
        remote=tuple(args.remote),
        colours=Colours(args.home_colour),
        lockstep=args.lockstep,
        idle_step_s=args.idle_step_s,
        give_up_s=args.give_up_s,
        speed=args.speed,
        vision_model=args.vision_model,
        transition_s=args.transition_s,
    )
    return serve(
        scenario,
        options,
        addresses,
        seed=args.seed,
        duration_s=args.duration,
        observers=observers,
    )
