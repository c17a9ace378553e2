"""The four UDP streams of one server, opened together and closed together.

Vision and referee commands are sent, wheel commands and placements received (see
:mod:`mirosot_sim.net.sockets`). :meth:`Endpoints.wait` blocks until a datagram arrives or a
wall-clock deadline passes (``select`` has microsecond resolution, unlike ``epoll``'s
milliseconds: it matters for the pacing of frames); a deadline already passed is one look, so a
server running late still reads its input. :meth:`Endpoints.drain` reads everything waiting on
the streams the wait found readable, never blocking.
"""

from __future__ import annotations

import select
import socket
import time
from collections.abc import Iterator
from dataclasses import dataclass

from mirosot_sim.net.codec import RECEIVE_BUFFER_BYTES
from mirosot_sim.net.sockets import Address, receiver, receiver_plan, sender

COMMANDS, PLACEMENT = "commands", "placement"
MAX_DRAIN = 1000  # datagrams read per stream per drain: a flood cannot starve the loop


@dataclass(frozen=True, slots=True)
class StreamAddresses:
    """Where each stream goes: vision and referee targets, the commands and placement ports."""

    vision: Address
    referee: Address
    commands_port: int
    placement_port: int


class Endpoints:
    """Open sockets of one server (close them with :meth:`close` or ``with``)."""

    def __init__(self, addresses: StreamAddresses) -> None:
        self.addresses = addresses
        opened: list[socket.socket] = []
        try:
            self._commands = receiver(receiver_plan(addresses.commands_port), "commands")
            opened.append(self._commands)
            placement_plan = receiver_plan(addresses.placement_port, addresses.referee)
            self._placement = receiver(placement_plan, "placement")
            opened.append(self._placement)
            self._vision = sender(addresses.vision)
            opened.append(self._vision)
            self._referee = sender(addresses.referee)
            opened.append(self._referee)
        except BaseException:
            for s in opened:
                s.close()
            raise
        self._vision_target = (addresses.vision.host, addresses.vision.port)
        self._referee_target = (addresses.referee.host, addresses.referee.port)
        self._readable = [self._commands, self._placement]
        self._streams = ((self._commands, COMMANDS), (self._placement, PLACEMENT))
        # the streams the last wait found readable (at first: all)
        self._ready: tuple[tuple[socket.socket, str], ...] = self._streams
        self.sent = {"vision": 0, "referee": 0}

    def send_vision(self, data: bytes) -> None:
        self._send(self._vision, data, self._vision_target, "vision")

    def send_referee(self, data: bytes) -> None:
        self._send(self._referee, data, self._referee_target, "referee")

    def _send(self, sock: socket.socket, data: bytes, target: tuple[str, int], what: str) -> None:
        try:
            sock.sendto(data, target)
        except OSError:  # e.g. nobody listening on a unicast port (ICMP refused): not ours
            return
        self.sent[what] += 1

    def wait(self, deadline: float) -> bool:
        """Block until a datagram is waiting or ``time.perf_counter()`` reaches ``deadline``
        (one already passed: only look); True when something can be read."""
        timeout = max(deadline - time.perf_counter(), 0.0)
        ready, _, _ = select.select(self._readable, [], [], timeout)
        if not ready:
            return False
        self._ready = tuple((sock, stream) for sock, stream in self._streams if sock in ready)
        return True

    def drain(self) -> Iterator[tuple[str, bytes]]:
        """Every datagram waiting now on the streams the last :meth:`wait` found readable (one
        that came on another since waits for the next wait), as (stream, bytes), commands
        first."""
        for sock, stream in self._ready:
            for _ in range(MAX_DRAIN):
                try:
                    data = sock.recv(RECEIVE_BUFFER_BYTES)
                except (BlockingIOError, InterruptedError):
                    break
                except OSError:  # e.g. ICMP errors surfacing on a UDP socket: not input
                    continue
                yield stream, data

    def close(self) -> None:
        for s in (self._commands, self._placement, self._vision, self._referee):
            s.close()

    def __enter__(self) -> Endpoints:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
