"""The server's wait and drain: input is read even when the server runs late, stream by stream
(loopback only)."""

from __future__ import annotations

import socket
import time

from wire import free_port

from mirosot_sim.net.endpoints import COMMANDS, PLACEMENT, Endpoints, StreamAddresses
from mirosot_sim.net.sockets import Address


def _endpoints() -> tuple[Endpoints, StreamAddresses]:
    addresses = StreamAddresses(
        Address("127.0.0.1", free_port()),
        Address("127.0.0.1", free_port()),
        free_port(),
        free_port(),
    )
    return Endpoints(addresses), addresses


def _until_readable(endpoints: Endpoints) -> bool:
    """Loopback delivery is immediate, but give it up to 1 s on a busy machine."""
    return endpoints.wait(time.perf_counter() + 1.0)


def test_a_passed_deadline_still_reads_what_is_waiting() -> None:
    endpoints, addresses = _endpoints()
    with endpoints, socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as team:
        assert not endpoints.wait(time.perf_counter() - 1.0)  # nothing there: no
        team.sendto(b"\x0a\x00", ("127.0.0.1", addresses.commands_port))
        assert _until_readable(endpoints)
        assert endpoints.wait(time.perf_counter() - 1.0)  # late, and a datagram waits: yes
        assert list(endpoints.drain()) == [(COMMANDS, b"\x0a\x00")]
        assert not endpoints.wait(time.perf_counter() - 1.0)  # read once only
        assert list(endpoints.drain()) == []


def test_waits_and_drains_read_every_datagram_of_both_streams_in_order() -> None:
    endpoints, addresses = _endpoints()
    with endpoints, socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as team:
        team.sendto(b"p", ("127.0.0.1", addresses.placement_port))
        for k in range(3):
            team.sendto(bytes([k]), ("127.0.0.1", addresses.commands_port))
        got: list[tuple[str, bytes]] = []
        deadline = time.perf_counter() + 2.0
        while len(got) < 4 and endpoints.wait(deadline):
            got += endpoints.drain()
        assert [data for stream, data in got if stream == COMMANDS] == [b"\x00", b"\x01", b"\x02"]
        assert [data for stream, data in got if stream == PLACEMENT] == [b"p"]
