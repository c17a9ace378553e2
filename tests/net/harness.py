"""Runs ``serve`` in a thread against a :class:`wire.Client` on loopback (127.0.0.1 only)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wire import BLUE, YELLOW, Client, free_port

from mirosot_sim.match.scenario import Scenario, load_scenario
from mirosot_sim.net.endpoints import StreamAddresses
from mirosot_sim.net.rejections import Rejections
from mirosot_sim.net.run import serve
from mirosot_sim.net.server import ServeOptions, ServeOutcome
from mirosot_sim.net.sockets import Address

ROOT = Path(__file__).resolve().parents[2]
KICKOFF = ROOT / "scenarios" / "kickoff_3v3.yaml"
FIRASIM = ROOT / "configs" / "firasim-vss.yaml"


def scenario(*overrides: str | Path) -> Scenario:
    return load_scenario(KICKOFF, config_overrides=tuple(overrides))


@dataclass
class Played:
    """What the client saw and what the server returned."""

    outcome: ServeOutcome
    frames: list[Any] = field(default_factory=list)
    fouls: list[Any] = field(default_factory=list)


def play(
    match: Scenario,
    options: ServeOptions,
    on_frame: Callable[[Client, Any, int], None],
    *,
    duration_s: float,
    seed: int | None = 1,
    timeout_s: float = 20.0,
    observers: tuple[Any, ...] = (),
) -> Played:
    """Serve ``match`` and answer each new frame with ``on_frame(client, frame, k)``."""
    commands_port, placement_port = free_port(), free_port()
    client = Client(commands_port, placement_port)
    addresses = StreamAddresses(
        Address("127.0.0.1", client.vision_port),
        Address("127.0.0.1", client.referee_port),
        commands_port,
        placement_port,
    )
    box: dict[str, Any] = {}

    def server() -> None:
        try:
            box["outcome"] = serve(
                match,
                options,
                addresses,
                seed=seed,
                duration_s=duration_s,
                observers=observers,
                rejections=Rejections(interval_s=3600.0),
            )
        except BaseException as exc:  # surfaced in the test thread
            box["error"] = exc

    thread = threading.Thread(target=server, daemon=True)
    thread.start()
    frames: list[Any] = []
    try:
        for _ in range(100000):  # bounded: each turn is a frame or a short wait
            env = client.next_frame(timeout_s=0.2)
            if env is None:
                if not thread.is_alive():
                    break
                continue
            frames.append(env)
            on_frame(client, env, len(frames))
        thread.join(timeout_s)
    finally:
        client.close()
    if "error" in box:
        raise box["error"]
    assert not thread.is_alive(), "the server did not end"
    return Played(box["outcome"], frames, client.fouls)


def placing_both(
    blue: dict[int, tuple[float, float, float]],
    yellow: dict[int, tuple[float, float, float]],
    robots_per_colour: int,
) -> Callable[[Client, Any, int], None]:
    """An answer for both colours: each colour's placement (headings in degrees) on every frame
    once a referee command has come, as such software does, and every robot stopped."""
    stop = {n: (0.0, 0.0) for n in range(robots_per_colour)}

    def answer(client: Client, env: Any, k: int) -> None:
        if client.fouls:
            client.send_placement(BLUE, blue)
            client.send_placement(YELLOW, yellow)
        client.send_wheels(False, stop)
        client.send_wheels(True, stop)

    return answer
