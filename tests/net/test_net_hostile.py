"""What arrives on a port is what it claims to be, and a replacement stays inside the world.

- Decoding is strict at every depth: a field a message does not have, at any level, makes the
  datagram malformed (the bytes of another message are never taken for ours); a placement
  without a colour on the wire is blue (proto3 leaves out the enum's 0, as VSSReferee's own
  messages do), one of no team is malformed; the other port's message is counted as
  ``wrong_port``. The cases are generated from the protocol's tables (:mod:`wire`, written
  without the server's files): every message filled in, every single field alone, an unknown
  field at every depth.
- A replacement (``Packet.replace``, honoured where the referee runs no restarts) is refused
  and counted as ``outside_world`` when a robot or the ball would stand outside the walls or the
  ball would move faster than a robot can hit it; inside, it is applied.
"""

from __future__ import annotations

import itertools
import math
import struct
import time
from pathlib import Path
from typing import Any

import pytest
from harness import play, scenario
from wire import BLUE, POOL, Client, Packet, RefPlacement

from mirosot_sim.config import default_config
from mirosot_sim.net import codec
from mirosot_sim.net.colours import BLUE as BLUE_COLOUR
from mirosot_sim.net.server import ServeOptions
from mirosot_sim.strategy.commands import CommandLimits

ALL_STOP = {0: (0.0, 0.0), 1: (0.0, 0.0), 2: (0.0, 0.0)}
MESSAGES = [m.full_name for f in ("test_sim.proto", "test_ref.proto")
            for m in POOL.FindFileByName(f).message_types_by_name.values()]  # fmt: skip
VALUE = {1: 0.25, 13: 1, 8: True, 14: 1}  # double, uint32, bool, enum (a valid value)


def _class(full_name: str) -> Any:
    from google.protobuf import message_factory

    return message_factory.GetMessageClass(POOL.FindMessageTypeByName(full_name))


def filled(message: Any) -> Any:
    """``message`` with every field set (one element of a repeated one), recursively."""
    for fd in message.DESCRIPTOR.fields:
        if fd.message_type is not None:
            sub = getattr(message, fd.name)
            filled(sub.add() if fd.is_repeated else sub)
        elif fd.is_repeated:
            getattr(message, fd.name).append(VALUE[fd.type])
        else:
            setattr(message, fd.name, VALUE[fd.type])
    return message


def leaf_paths(descriptor: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every scalar field of a message tree, as the path of field descriptors to it."""
    out = []
    for fd in descriptor.fields:
        if fd.message_type is not None:
            out += leaf_paths(fd.message_type, (*prefix, fd))
        else:
            out.append((*prefix, fd))
    return out


def with_only(cls: Any, path: tuple[Any, ...]) -> Any:
    message = cls()
    node = message
    for fd in path[:-1]:
        node = getattr(node, fd.name).add() if fd.is_repeated else getattr(node, fd.name)
    setattr(node, path[-1].name, VALUE[path[-1].type])
    return message


def message_paths(descriptor: Any, prefix: tuple[int, ...] = ()) -> list[tuple[int, ...]]:
    """The field numbers leading to every message of a tree (the root: ())."""
    out = [prefix]
    for fd in descriptor.fields:
        if fd.message_type is not None:
            out += message_paths(fd.message_type, (*prefix, fd.number))
    return out


def _varint(n: int) -> bytes:
    out = b""
    while True:
        low, n = n & 0x7F, n >> 7
        out += bytes([low | (0x80 if n else 0)])
        if not n:
            return out


def unknown_at(path: tuple[int, ...]) -> bytes:
    """Bytes that, appended to a message, put an unknown field (number 99) in the sub-message
    at ``path`` (a singular sub-message merges with its earlier occurrence)."""
    inner = _varint(99 << 3) + b"\x01"
    for number in reversed(path):
        inner = _varint(number << 3 | 2) + _varint(len(inner)) + inner
    return inner


PACKET, PLACEMENT = "testclient.sim.Packet", "testclient.ref.VSSRef_Placement"


@pytest.mark.parametrize("name", MESSAGES)
def test_every_message_filled_in_is_taken_only_on_its_own_port(name: str) -> None:
    data = filled(_class(name)()).SerializeToString()
    as_packet, as_placement = codec.decode_packet(data), codec.decode_placement(data)
    if name == PACKET:
        assert isinstance(as_packet, codec.DecodedPacket) and as_packet.commands
        assert as_placement == codec.Rejected(codec.WRONG_PORT, as_placement.detail)
    elif name == PLACEMENT:
        assert isinstance(as_placement, codec.DecodedPlacement) and as_placement.robots
        assert as_packet == codec.Rejected(codec.WRONG_PORT, as_packet.detail)
    else:
        assert as_packet == codec.Rejected(codec.MALFORMED, as_packet.detail)
        assert as_placement == codec.Rejected(codec.MALFORMED, as_placement.detail)


@pytest.mark.parametrize(
    ("name", "path"),
    [(n, p) for n in (PACKET, PLACEMENT) for p in leaf_paths(_class(n).DESCRIPTOR)],
    ids=lambda x: x if isinstance(x, str) else ".".join(fd.name for fd in x),
)
def test_one_field_alone_is_never_the_other_port_s_message(name: str, path: Any) -> None:
    data = with_only(_class(name), path).SerializeToString()
    own, other = (
        (codec.decode_packet, codec.decode_placement)
        if name == PACKET
        else (codec.decode_placement, codec.decode_packet)
    )
    assert not isinstance(other(data), codec.DecodedPacket | codec.DecodedPlacement)
    decoded = own(data)
    assert not isinstance(decoded, codec.Rejected), decoded


@pytest.mark.parametrize(
    ("name", "path"),
    [(n, p) for n in (PACKET, PLACEMENT) for p in message_paths(_class(n).DESCRIPTOR)],
    ids=str,
)
def test_an_unknown_field_at_any_depth_is_malformed(name: str, path: tuple[int, ...]) -> None:
    good = filled(_class(name)()).SerializeToString()
    decode = codec.decode_packet if name == PACKET else codec.decode_placement
    assert not isinstance(decode(good), codec.Rejected)
    assert decode(good + unknown_at(path)).reason == codec.MALFORMED  # type: ignore[union-attr]


@pytest.mark.parametrize("colour", [2, 7])  # NONE, out of the enum
def test_a_placement_of_no_team_is_malformed(colour: int) -> None:
    placement = RefPlacement()
    placement.world.robots.add(robot_id=0, x=-0.5, y=0.0, orientation=0.0)
    data = placement.SerializeToString() + bytes([0x0A, 2, 0x08, colour])  # world.teamColor
    decoded = codec.decode_placement(data)
    assert isinstance(decoded, codec.Rejected) and decoded.reason == codec.MALFORMED


def test_a_proto3_blue_placement_has_no_colour_on_the_wire_and_is_blue() -> None:
    # VSSReferee's Frame is proto3: teamColor BLUE (0) and robot_id 0 are not sent. Robot 0 at
    # (-0.5, 0.25) facing 90 degrees: world { robots { x: -0.5 y: 0.25 orientation: 90 } }
    robot = b"\x11" + struct.pack("<d", -0.5) + b"\x19" + struct.pack("<d", 0.25)
    robot += b"\x21" + struct.pack("<d", 90.0)
    frame = b"\x12" + bytes([len(robot)]) + robot
    decoded = codec.decode_placement(b"\x0a" + bytes([len(frame)]) + frame)
    assert isinstance(decoded, codec.DecodedPlacement), decoded
    assert decoded.colour == BLUE_COLOUR
    (only,) = decoded.robots
    assert (only.yellow, only.number, only.x, only.y) == (False, 0, -0.5, 0.25)
    assert only.theta == pytest.approx(math.pi / 2)


def test_each_port_counts_the_other_port_s_message_and_nothing_is_applied() -> None:
    def answer(client: Client, env: Any, k: int) -> None:
        if k == 1:  # during the kick-off's transition
            packet = Packet()
            packet.cmd.robot_commands.add(id=0, yellowteam=False, wheel_left=1.0, wheel_right=1.0)
            client.send_raw(packet.SerializeToString(), placement=True)
            placement = RefPlacement()
            placement.world.teamColor = BLUE
            placement.world.robots.add(robot_id=0, x=-0.5, y=0.0, orientation=0.0)
            client.send_raw(placement.SerializeToString())  # to the commands port
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True, transition_s=0.25)
    played = play(scenario(), options, answer, duration_s=0.4)
    ignored = played.outcome.network["ignored"]
    assert ignored["wrong_port"] == 2 and played.outcome.network["ignored_total"] == 2
    (event,) = [e for e in played.outcome.result.events if e["kind"] == "placement"]
    assert event["reason"] == "no placement from the team"  # the Packet did not end it
    assert event["t"] == pytest.approx(0.25)


# --- replacements within the world -----------------------------------------------------------
CONFIG = default_config()
HL, HW = CONFIG.field.length_m / 2, CONFIG.field.width_m / 2
TOP_BALL = CommandLimits.of(CONFIG).ball_speed_mps
#: Robot positions: inside (applied), then outside the walls by any side, a corner, far away.
ROBOTS_IN = [(-0.5, 0.3), (0.2, -0.4), (HL - 0.1, HW - 0.1 - CONFIG.field.corner_leg_m)]
ROBOTS_OUT = [(9.0, 9.0), (HL + 0.2, 0.0), (-HL - 0.2, 0.0), (0.0, HW + 0.01), (0.0, -HW),
              (HL - 0.01, HW - 0.01), (-1e6, 0.0)]  # fmt: skip
#: Balls (x, y, vx, vy): inside and no faster than a hit, then outside or too fast.
BALLS_IN = [(-0.1, 0.4, 0.0, 0.0), (0.3, -0.2, 0.6 * TOP_BALL, 0.0)]
BALLS_OUT = [(9.0, 9.0, 0.0, 0.0), (0.0, HW + 0.05, 0.0, 0.0), (0.0, 0.0, 1e6, 0.0),
             (0.0, 0.0, TOP_BALL, 0.1 * TOP_BALL)]  # fmt: skip


def _send_robot(client: Client, number: int, x: float, y: float) -> None:
    packet = Packet()
    r = packet.replace.robots.add(yellowteam=False, turnon=True)
    r.position.robot_id, r.position.x, r.position.y, r.position.orientation = number, x, y, 0.0
    client.send_raw(packet.SerializeToString())


def test_replacements_outside_the_walls_or_too_fast_are_refused_and_counted(
    tmp_path: Path,
) -> None:
    drill = tmp_path / "drill.yaml"
    drill.write_text(
        "rules: {kickoff: false, free_ball: false, goal_kick: false, penalty_kick: false}\n"
    )
    sends = [("robot", p) for p in ROBOTS_OUT + ROBOTS_IN] + [
        ("ball", b) for b in BALLS_OUT + BALLS_IN
    ]

    def answer(client: Client, env: Any, k: int) -> None:
        if 1 <= k <= len(sends):
            what, value = sends[k - 1]
            if what == "robot":
                _send_robot(client, 2, *value)
            else:
                client.send_ball(*value)
        client.send_wheels(False, ALL_STOP)

    options = ServeOptions(remote=("home",), lockstep=True)
    played = play(scenario(drill), options, answer, duration_s=(len(sends) + 3) / 60)
    outside = len(ROBOTS_OUT) + len(BALLS_OUT)
    assert played.outcome.network["ignored"]["outside_world"] == outside
    placed = [e for e in played.outcome.result.events if e["kind"] == "replacement"]
    assert len(placed) == len(ROBOTS_IN) + len(BALLS_IN)
    for frame in played.frames:  # nothing ever stood outside the walls
        ball = frame.frame.ball
        assert abs(ball.x) < HL + CONFIG.field.goal_depth_m and abs(ball.y) < HW
        assert math.hypot(ball.vx, ball.vy) <= TOP_BALL + 1e-6
        for r in itertools.chain(frame.frame.robots_blue, frame.frame.robots_yellow):
            assert abs(r.x) < HL and abs(r.y) < HW


# --- pacing: a slow speed does not delay giving up ---------------------------------------------
@pytest.mark.parametrize("speed", [0.001, 0.05])
def test_at_a_slow_speed_a_silent_team_is_given_up_on_time(speed: float) -> None:
    options = ServeOptions(remote=("home",), speed=speed, give_up_s=0.5, transition_s=0.0)
    t0 = time.monotonic()
    played = play(scenario(), options, lambda c, e, k: None, duration_s=1.0)
    assert played.outcome.gave_up is not None and "silent for 0.5 s" in played.outcome.gave_up
    assert time.monotonic() - t0 < 3.0  # a frame every 17 s at 0.001: not waited for
