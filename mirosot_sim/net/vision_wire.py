"""The ``Environment`` datagram written straight to protobuf wire bytes (no message objects).

A vision frame goes out every camera tick, so building it as protobuf objects (one per robot,
seven attribute sets each, then serialising) is a large share of a lockstep round. The wire
format of the fields a frame uses is simple: each field is a *tag* (field number << 3 | wire
type) then a varint (``uint32``), eight little-endian bytes (``double``) or a length and the bytes
of a sub-message, fields in field-number order. Here a robot or the ball is one
``struct.pack``; the parts that never change in a match (the ``Field``, each robot's list tag,
length and number) are bytes made once. The field numbers and types are read from the message
classes of :mod:`mirosot_sim.net.messages` (the ``.proto`` files stay the one definition), and the
bytes are those ``Environment.SerializeToString`` gives for the same values (the tests check).

Units: metres, m/s, radians, rad/s, as in the frame.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence
from typing import Any

from google.protobuf.descriptor import FieldDescriptor

from mirosot_sim.config.schema import FieldConfig
from mirosot_sim.net import messages

_WIRE_TYPE = {
    FieldDescriptor.TYPE_UINT32: 0,  # varint
    FieldDescriptor.TYPE_DOUBLE: 1,  # 64-bit
    FieldDescriptor.TYPE_MESSAGE: 2,  # length-delimited
}
_DOUBLES = 6  # a Robot's x .. vorientation, a Ball's x .. vz
DOUBLE_FIELD_BYTES = 1 + 8  # a one-byte tag and the double


def tag(message: Any, name: str) -> int:
    """The tag of field ``name`` of a message class: one byte (the struct formats rely on it)."""
    field = message.DESCRIPTOR.fields_by_name[name]
    value = int(field.number) << 3 | _WIRE_TYPE[field.type]
    if value > 0x7F:
        raise ValueError(f"{message.DESCRIPTOR.name}.{name}: a tag of more than one byte")
    return value


def varint(value: int) -> bytes:
    """``value`` (>= 0) as a protobuf varint: seven bits a byte, low first."""
    out = bytearray()
    while value > 0x7F:
        out.append(value & 0x7F | 0x80)
        value >>= 7
    out.append(value)
    return bytes(out)


def _double_tags(message: Any, names: Sequence[str]) -> tuple[int, ...]:
    tags = tuple(tag(message, n) for n in names)
    numbers = [message.DESCRIPTOR.fields_by_name[n].number for n in names]
    assert numbers == sorted(numbers) and len(tags) == _DOUBLES, names  # field-number order
    return tags


_ROBOT_TAGS = _double_tags(messages.Robot, ("x", "y", "orientation", "vx", "vy", "vorientation"))
_BALL_TAGS = _double_tags(messages.Ball, ("x", "y", "z", "vx", "vy", "vz"))
_ROBOT_DOUBLES = struct.Struct("<" + "Bd" * _DOUBLES)
_BALL = struct.Struct("<BB" + "Bd" * _DOUBLES)  # the Frame's ball tag and length, then the ball
_BALL_BYTES = _DOUBLES * DOUBLE_FIELD_BYTES
_BALL_HEAD = (tag(messages.Frame, "ball"), _BALL_BYTES)
ROBOTS_BLUE = tag(messages.Frame, "robots_blue")
ROBOTS_YELLOW = tag(messages.Frame, "robots_yellow")
_ROBOT_ID = tag(messages.Robot, "robot_id")
_STEP = bytes([tag(messages.Environment, "step")])
_FRAME = bytes([tag(messages.Environment, "frame")])
_GOALS_BLUE = bytes([tag(messages.Environment, "goals_blue")])
_GOALS_YELLOW = bytes([tag(messages.Environment, "goals_yellow")])
_SMALL = [bytes([v]) for v in range(0x80)]  # the varints of 0..127 (scores, small steps)


def robot_head(robots_tag: int, number: int) -> bytes:
    """The constant start of a robot in a frame: its list's tag (:data:`ROBOTS_BLUE` or
    :data:`ROBOTS_YELLOW`), the robot's length and its ``robot_id``."""
    number_field = bytes([_ROBOT_ID]) + varint(number)
    return (
        bytes([robots_tag])
        + varint(len(number_field) + _DOUBLES * DOUBLE_FIELD_BYTES)
        + number_field
    )


def robot(
    head: bytes, x: float, y: float, theta: float, vx: float, vy: float, omega: float
) -> bytes:
    """A robot of a frame: :func:`robot_head` then its pose (m, m, rad) and velocity (m/s, m/s,
    rad/s)."""
    tx, ty, tt, tvx, tvy, tw = _ROBOT_TAGS
    return head + _ROBOT_DOUBLES.pack(tx, x, ty, y, tt, theta, tvx, vx, tvy, vy, tw, omega)


def ball(x: float, y: float, vx: float, vy: float, z: float = 0.0) -> bytes:
    """The ball of a frame: position (m) and velocity (m/s) on the floor, ``z`` the height of
    its centre (m; the ball's radius at rest on the floor), vz zero."""
    tx, ty, tz, tvx, tvy, tvz = _BALL_TAGS
    return _BALL.pack(*_BALL_HEAD, tx, x, ty, y, tz, z, tvx, vx, tvy, vy, tvz, 0.0)


def field_part(field: FieldConfig) -> bytes:
    """The ``field`` entry of an Environment (the field's size), serialised once per match."""
    env = messages.Environment()
    env.field.width, env.field.length = field.width_m, field.length_m
    env.field.goal_width, env.field.goal_depth = field.goal_width_m, field.goal_depth_m
    data: bytes = env.SerializeToString()
    return data


def _uint(value: int) -> bytes:
    return _SMALL[value] if 0 <= value < 0x80 else varint(value)


def environment(
    step: int,
    frame_parts: Iterable[bytes],
    field: bytes,
    goals_blue: int,
    goals_yellow: int,
) -> bytes:
    """One Environment: ``frame_parts`` are the frame's entries in field-number order (the
    :func:`ball`, then the yellow robots, then the blue ones; none: no frame), ``field`` a
    :func:`field_part`."""
    frame = b"".join(frame_parts)
    parts = [_STEP, _uint(step)]
    if frame:
        parts += (_FRAME, _uint(len(frame)), frame)
    parts += (field, _GOALS_BLUE, _uint(goals_blue), _GOALS_YELLOW, _uint(goals_yellow))
    return b"".join(parts)
