"""Datagrams to and from plain values: vision frames, referee commands, packets, placements.

Outgoing (:func:`encode_environment`, :func:`encode_referee`): SI values in, bytes out, every
datagram under :data:`MAX_DATAGRAM_BYTES` (the league's clients read into a 1024-byte buffer).
Incoming (:func:`decode_packet`, :func:`decode_placement`): bytes in, frozen values out, or a
:class:`Rejected` naming the reason (one of :data:`REASONS`). Decoding checks what the bytes
alone can tell: size, wire format, no field the message does not have at any depth (a field of
another message's bytes is never taken for one of ours), finite numbers; the other port's message
is told apart (``wrong_port``). Whose robot a command is for, and whether a replacement is inside
the world, is the server's business.

Units at the edge, as the league's programs send them: vision in metres, m/s, radians, rad/s;
wheel commands in rad/s; the headings of a ``VSSRef_Placement`` and of a FIRASim
``Packet.replace`` in **degrees** (VSSReferee's formations are written in degrees and it passes
them to FIRASim unchanged; FIRASim's replacement turns them into radians). The decoded values
here are radians (:data:`PLACEMENT_ANGLE_UNIT` names the wire's unit).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from google.protobuf.message import DecodeError
from google.protobuf.unknown_fields import UnknownFieldSet

from mirosot_sim.config.schema import FieldConfig
from mirosot_sim.net import messages, vision_wire
from mirosot_sim.net.colours import BLUE, YELLOW

MAX_DATAGRAM_BYTES = 1024
"""No datagram we send is this long or longer; a longer one received is rejected."""

RECEIVE_BUFFER_BYTES = 65536
"""Read size of the receiving sockets: large enough to see that a datagram is oversized."""

# reasons for ignoring a datagram or a part of it (the keys of the counts in the result)
OVERSIZED = "oversized"
MALFORMED = "malformed"
NON_FINITE = "non_finite"
WRONG_PORT = "wrong_port"  # the other port's message: a placement on the commands port, ...
OUTSIDE_WORLD = "outside_world"  # a replacement off the field or faster than the physics allows
UNKNOWN_ROBOT = "unknown_robot"
OTHER_COLOUR = "other_colour"
REPLACE_REFUSED = "replace_refused"
PLACEMENT_REFUSED = "placement_refused"
REASONS = (
    OVERSIZED,
    MALFORMED,
    NON_FINITE,
    WRONG_PORT,
    OUTSIDE_WORLD,
    UNKNOWN_ROBOT,
    OTHER_COLOUR,
    REPLACE_REFUSED,
    PLACEMENT_REFUSED,
)

PLACEMENT_ANGLE_UNIT = "degrees"
"""The unit of the headings of placements and replacements on the wire."""

RobotRow = tuple[int, float, float, float, float, float, float]
"""One robot of a frame: number (from 0 in its colour), x, y (m), theta (rad), vx, vy (m/s),
omega (rad/s)."""

# restarts as referee fouls: the event kind -> the Foul name
FOUL_OF_EVENT = {
    "kickoff": "KICKOFF",
    "free_ball": "FREE_BALL",
    "goal_kick": "GOAL_KICK",
    "penalty": "PENALTY_KICK",
}

# free-ball quarters (sign of x, sign of y) -> quadrant, counted counter-clockwise from (+x, +y)
QUADRANT_OF_QUARTER = {(1, 1): 1, (-1, 1): 2, (-1, -1): 3, (1, -1): 4}


@dataclass(frozen=True, slots=True)
class Rejected:
    """A datagram, or one item of it, that is ignored, and why (one of :data:`REASONS`)."""

    reason: str
    detail: str = ""


@dataclass(frozen=True, slots=True)
class WheelCommand:
    """Wheel angular speeds (rad/s, positive forwards) for robot ``number`` of a colour."""

    yellow: bool
    number: int
    left_rad_s: float
    right_rad_s: float


@dataclass(frozen=True, slots=True)
class RobotPlace:
    """A pose (m, m, rad) for robot ``number`` of a colour (the wire's degrees turned into
    radians)."""

    yellow: bool
    number: int
    x: float
    y: float
    theta: float


@dataclass(frozen=True, slots=True)
class BallPlace:
    """A ball position (m) and velocity (m/s)."""

    x: float
    y: float
    vx: float
    vy: float


@dataclass(frozen=True, slots=True)
class DecodedPacket:
    """What a ``Packet`` asks for; ``rejected``: the items of it that were not finite."""

    commands: tuple[WheelCommand, ...]
    robots: tuple[RobotPlace, ...]
    ball: BallPlace | None
    has_replacement: bool
    rejected: tuple[Rejected, ...]


@dataclass(frozen=True, slots=True)
class DecodedPlacement:
    """A ``VSSRef_Placement``: the colour's robot poses."""

    colour: str
    robots: tuple[RobotPlace, ...]
    rejected: tuple[Rejected, ...]


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _strict(message: Any) -> bool:
    """No field ``message`` does not have, at any depth (proto2 keeps those, and enum values
    out of range, as unknown fields)."""
    if len(UnknownFieldSet(message)):
        return False
    for fd, value in message.ListFields():
        if fd.message_type is not None:
            items = value if fd.is_repeated else (value,)
            if not all(_strict(v) for v in items):
                return False
    return True


def _parse(cls: Any, data: bytes) -> Any:
    """The message in ``data``, or a :class:`Rejected` (also for bytes that parse but carry
    none of the message's fields, or fields it does not have at any depth: another message's
    bytes)."""
    if len(data) >= MAX_DATAGRAM_BYTES:
        return Rejected(OVERSIZED, f"{len(data)} bytes")
    try:
        message = cls.FromString(data)
    except (DecodeError, RuntimeWarning, ValueError) as exc:
        return Rejected(MALFORMED, type(exc).__name__)
    if not message.ListFields():
        return Rejected(MALFORMED, "no field of the message")
    if not _strict(message):  # bytes of some other message
        return Rejected(MALFORMED, "a field the message does not have")
    return message


def _other_port(rejected: Rejected, data: bytes, other: Any, what: str) -> Rejected:
    """``rejected``, or ``wrong_port`` when the bytes are the other port's message."""
    if rejected.reason != MALFORMED:
        return rejected
    message = _parse(other, data)
    if isinstance(message, Rejected):
        return rejected
    return Rejected(WRONG_PORT, what)


def decode_packet(data: bytes) -> DecodedPacket | Rejected:
    """A team's ``Packet``: its wheel commands and replacement (non-finite items rejected)."""
    packet = _parse(messages.Packet, data)
    if isinstance(packet, Rejected):
        placement = "a placement (VSSRef_Placement) on the commands port"
        return _other_port(packet, data, messages.VSSRef_Placement, placement)
    rejected: list[Rejected] = []
    commands = []
    isfinite = math.isfinite
    for c in packet.cmd.robot_commands:  # every frame: each field read once
        left, right = c.wheel_left, c.wheel_right
        if isfinite(left) and isfinite(right):
            commands.append(WheelCommand(c.yellowteam, c.id, left, right))
        else:
            rejected.append(Rejected(NON_FINITE, f"wheel speeds of robot {c.id}"))
    if not packet.HasField("replace"):
        return DecodedPacket(tuple(commands), (), None, False, tuple(rejected))
    robots, ball = _replacement(packet.replace, rejected)
    return DecodedPacket(tuple(commands), robots, ball, True, tuple(rejected))


def _replacement(
    replace: Any, rejected: list[Rejected]
) -> tuple[tuple[RobotPlace, ...], BallPlace | None]:
    """The finite robot poses and ball of a ``Replacement`` (the others added to ``rejected``)."""
    robots = []
    for r in replace.robots:
        p = r.position
        if _finite(p.x, p.y, p.orientation):
            theta = math.radians(p.orientation)
            robots.append(RobotPlace(r.yellowteam, p.robot_id, p.x, p.y, theta))
        else:
            rejected.append(Rejected(NON_FINITE, f"replacement of robot {p.robot_id}"))
    ball = None
    if replace.HasField("ball"):
        b = replace.ball
        if _finite(b.x, b.y, b.vx, b.vy):
            ball = BallPlace(b.x, b.y, b.vx, b.vy)
        else:
            rejected.append(Rejected(NON_FINITE, "ball replacement"))
    return tuple(robots), ball


def decode_placement(data: bytes) -> DecodedPlacement | Rejected:
    """A team's ``VSSRef_Placement`` (its colour and robot poses; non-finite poses rejected).

    VSSReferee's messages are proto3, where a field at its default is not sent: a blue team's
    placement (BLUE is 0) has no colour on the wire, so an absent colour is blue, as VSSReferee
    reads it. Another message's bytes are told apart by the fields, at every depth, instead."""
    placement = _parse(messages.VSSRef_Placement, data)
    if isinstance(placement, Rejected):
        packet = "a simulator Packet (commands, replacement) on the placement port"
        return _other_port(placement, data, messages.Packet, packet)
    world = placement.world
    colour = {messages.COLOR["BLUE"]: BLUE, messages.COLOR["YELLOW"]: YELLOW}.get(world.teamColor)
    if colour is None:  # VSSRef's NONE, or a value the enum does not have
        return Rejected(MALFORMED, f"placement of no team (teamColor {world.teamColor})")
    yellow = colour == YELLOW
    robots, rejected = [], []
    for r in world.robots:
        if _finite(r.x, r.y, r.orientation):
            robots.append(RobotPlace(yellow, r.robot_id, r.x, r.y, math.radians(r.orientation)))
        else:
            rejected.append(Rejected(NON_FINITE, f"placement of robot {r.robot_id}"))
    return DecodedPlacement(colour, tuple(robots), tuple(rejected))


def encode_environment(
    step: int,
    blue: Sequence[RobotRow],
    yellow: Sequence[RobotRow],
    ball: tuple[float, ...] | None,
    field: FieldConfig,
    goals_blue: int,
    goals_yellow: int,
) -> bytes:
    """One vision datagram: robots by colour, the ball (x, y, vx, vy and optionally z; None:
    not seen, the field left out), the field's size and the score
    (:mod:`mirosot_sim.net.vision_wire`; the server's
    :class:`~mirosot_sim.net.frames.FrameWriter` makes the same bytes per tick)."""
    parts = [] if ball is None else [vision_wire.ball(*ball)]
    for robots_tag, rows in ((vision_wire.ROBOTS_YELLOW, yellow), (vision_wire.ROBOTS_BLUE, blue)):
        for number, *row in rows:
            parts.append(vision_wire.robot(vision_wire.robot_head(robots_tag, number), *row))
    field_part = vision_wire.field_part(field)
    data = vision_wire.environment(step, parts, field_part, goals_blue, goals_yellow)
    assert len(data) < MAX_DATAGRAM_BYTES, len(data)  # 6 robots and a ball: about 450 bytes
    return data


def encode_referee(
    foul: str,
    colour: str | None,
    t_s: float,
    half: int,
    quadrant: int = 0,
) -> bytes:
    """One ``VSSRef_Command``: ``foul`` by name, the colour concerned (None: NONE), the
    simulated time (s), the half (1, 2) and the free-ball quadrant (0: none)."""
    command = messages.VSSRef_Command(
        foul=messages.FOUL[foul],
        teamcolor=messages.COLOR[colour.upper() if colour else "NONE"],
        foulQuadrant=quadrant,
        timestamp=t_s,
        gameHalf=half if half in (1, 2) else 0,
    )
    data: bytes = command.SerializeToString()
    return data


def encode_packet(
    commands: Iterable[WheelCommand] = (),
    robots: Iterable[RobotPlace] = (),
    ball: BallPlace | None = None,
) -> bytes:
    """A team's ``Packet`` (for clients: the bench's and the tests' own); replacement headings
    go out in degrees."""
    packet = messages.Packet()
    for c in commands:
        packet.cmd.robot_commands.add(
            id=c.number, yellowteam=c.yellow, wheel_left=c.left_rad_s, wheel_right=c.right_rad_s
        )
    for r in robots:
        place = packet.replace.robots.add(yellowteam=r.yellow, turnon=True)
        place.position.robot_id, place.position.x, place.position.y = r.number, r.x, r.y
        place.position.orientation = math.degrees(r.theta)
    if ball is not None:
        packet.replace.ball.x, packet.replace.ball.y = ball.x, ball.y
        packet.replace.ball.vx, packet.replace.ball.vy = ball.vx, ball.vy
    data: bytes = packet.SerializeToString()
    return data
