"""A team's side of the VSS protocol, written for the tests from the protocol's field tables
alone (not from the server's ``.proto`` files): message classes built by hand with
``descriptor_pb2``, and a loopback client that drives a remote team.

Every socket here sends to 127.0.0.1 only.
"""

from __future__ import annotations

import select
import socket
import time
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

F = descriptor_pb2.FieldDescriptorProto
D, U32, B, E, M = F.TYPE_DOUBLE, F.TYPE_UINT32, F.TYPE_BOOL, F.TYPE_ENUM, F.TYPE_MESSAGE
OPT, REP = F.LABEL_OPTIONAL, F.LABEL_REPEATED

# name: [(field, number, type, label, message/enum type)] as the protocol tables give them
SIMULATION: dict[str, list[Any]] = {
    "Ball": [("x", 1, D), ("y", 2, D), ("z", 3, D), ("vx", 4, D), ("vy", 5, D), ("vz", 6, D)],
    "Robot": [
        ("robot_id", 1, U32),
        ("x", 2, D),
        ("y", 3, D),
        ("orientation", 4, D),
        ("vx", 5, D),
        ("vy", 6, D),
        ("vorientation", 7, D),
    ],
    "Field": [("width", 1, D), ("length", 2, D), ("goal_width", 3, D), ("goal_depth", 4, D)],
    "Frame": [
        ("ball", 1, M, OPT, "Ball"),
        ("robots_yellow", 2, M, REP, "Robot"),
        ("robots_blue", 3, M, REP, "Robot"),
    ],
    "Command": [("id", 1, U32), ("yellowteam", 2, B), ("wheel_left", 6, D), ("wheel_right", 7, D)],
    "Commands": [("robot_commands", 1, M, REP, "Command")],
    "RobotReplacement": [("position", 1, M, OPT, "Robot"), ("yellowteam", 5, B), ("turnon", 6, B)],
    "BallReplacement": [("x", 1, D), ("y", 2, D), ("vx", 3, D), ("vy", 4, D)],
    "Replacement": [
        ("ball", 1, M, OPT, "BallReplacement"),
        ("robots", 2, M, REP, "RobotReplacement"),
    ],
    "Packet": [("cmd", 1, M, OPT, "Commands"), ("replace", 2, M, OPT, "Replacement")],
    "Environment": [
        ("step", 1, U32),
        ("frame", 2, M, OPT, "Frame"),
        ("field", 3, M, OPT, "Field"),
        ("goals_blue", 4, U32),
        ("goals_yellow", 5, U32),
    ],
}
REFEREE_ENUMS = {
    "Foul": [
        "FREE_KICK",
        "PENALTY_KICK",
        "GOAL_KICK",
        "FREE_BALL",
        "KICKOFF",
        "STOP",
        "GAME_ON",
        "HALT",
    ],
    "Color": ["BLUE", "YELLOW", "NONE"],
    "Quadrant": ["NO_QUADRANT", "QUADRANT_1", "QUADRANT_2", "QUADRANT_3", "QUADRANT_4"],
    "Half": ["NO_HALF", "FIRST_HALF", "SECOND_HALF"],
}
REFEREE: dict[str, list[Any]] = {
    "Robot": [("robot_id", 1, U32), ("x", 2, D), ("y", 3, D), ("orientation", 4, D)],
    "Frame": [("teamColor", 1, E, OPT, "Color"), ("robots", 2, M, REP, "Robot")],
    "VSSRef_Command": [
        ("foul", 1, E, OPT, "Foul"),
        ("teamcolor", 2, E, OPT, "Color"),
        ("foulQuadrant", 3, E, OPT, "Quadrant"),
        ("timestamp", 4, D),
        ("gameHalf", 5, E, OPT, "Half"),
    ],
    "VSSRef_Placement": [("world", 1, M, OPT, "Frame")],
}


def _file(
    name: str, package: str, messages: dict[str, list[Any]], enums: dict[str, list[str]]
) -> descriptor_pb2.FileDescriptorProto:
    out = descriptor_pb2.FileDescriptorProto(name=name, package=package, syntax="proto2")
    for enum, values in enums.items():
        out.enum_type.add(name=enum).value.extend(
            descriptor_pb2.EnumValueDescriptorProto(name=v, number=k) for k, v in enumerate(values)
        )
    for message, fields in messages.items():
        m = out.message_type.add(name=message)
        for spec in fields:
            field_name, number, kind = spec[:3]
            label = spec[3] if len(spec) > 3 else OPT
            f = m.field.add(name=field_name, number=number, type=kind, label=label)
            if len(spec) > 4:
                f.type_name = f".{package}.{spec[4]}"
    return out


POOL = descriptor_pool.DescriptorPool()
POOL.Add(_file("test_sim.proto", "testclient.sim", SIMULATION, {}))
POOL.Add(_file("test_ref.proto", "testclient.ref", REFEREE, REFEREE_ENUMS))


def cls(package: str, name: str) -> Any:
    return message_factory.GetMessageClass(
        POOL.FindMessageTypeByName(f"testclient.{package}.{name}")
    )


Environment, Packet = cls("sim", "Environment"), cls("sim", "Packet")
RefCommand, RefPlacement = cls("ref", "VSSRef_Command"), cls("ref", "VSSRef_Placement")
FOUL = {name: k for k, name in enumerate(REFEREE_ENUMS["Foul"])}
FOUL_NAME = dict(enumerate(REFEREE_ENUMS["Foul"]))
BLUE, YELLOW, NONE = 0, 1, 2


def free_port() -> int:
    """A UDP port on 127.0.0.1 that is free now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Client:
    """One team's software on this machine: reads vision and referee, sends commands and
    placements, all by loopback unicast."""

    def __init__(self, commands_port: int, placement_port: int) -> None:
        self.vision = self._listen()
        self.referee = self._listen()
        self.out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.commands_target = ("127.0.0.1", commands_port)
        self.placement_target = ("127.0.0.1", placement_port)
        self.fouls: list[Any] = []
        self.last_step = -1

    @staticmethod
    def _listen() -> socket.socket:
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        return s

    @property
    def vision_port(self) -> int:
        return int(self.vision.getsockname()[1])

    @property
    def referee_port(self) -> int:
        return int(self.referee.getsockname()[1])

    def close(self) -> None:
        for s in (self.vision, self.referee, self.out):
            s.close()

    def _read_referee(self) -> None:
        while select.select([self.referee], [], [], 0)[0]:
            self.fouls.append(RefCommand.FromString(self.referee.recv(2048)))

    def next_frame(self, timeout_s: float = 5.0) -> Any | None:
        """The next frame with a new step (re-sent frames skipped), or None at the timeout;
        referee commands that came meanwhile are kept in ``fouls``."""
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            ready = select.select([self.vision, self.referee], [], [], left)[0]
            self._read_referee()
            if self.vision in ready:
                data = self.vision.recv(2048)
                assert len(data) < 1024
                env = Environment.FromString(data)
                if env.step != self.last_step:
                    self.last_step = env.step
                    return env
        return None

    def send_raw(self, data: bytes, placement: bool = False) -> None:
        self.out.sendto(data, self.placement_target if placement else self.commands_target)

    def send_wheels(self, yellow: bool, wheels: dict[int, tuple[float, float]]) -> None:
        packet = Packet()
        for rid, (left, right) in wheels.items():
            packet.cmd.robot_commands.add(
                id=rid, yellowteam=yellow, wheel_left=left, wheel_right=right
            )
        self.send_raw(packet.SerializeToString())

    def send_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        packet = Packet()
        packet.replace.ball.x, packet.replace.ball.y = x, y
        packet.replace.ball.vx, packet.replace.ball.vy = vx, vy
        self.send_raw(packet.SerializeToString())

    def send_placement(self, colour: int, robots: dict[int, tuple[float, float, float]]) -> None:
        """A ``VSSRef_Placement``: number -> (x, y, heading in degrees), as VSSReferee's own
        formations and team software write them."""
        placement = RefPlacement()
        placement.world.teamColor = colour
        for rid, (x, y, degrees) in robots.items():
            placement.world.robots.add(robot_id=rid, x=x, y=y, orientation=degrees)
        self.send_raw(placement.SerializeToString(), placement=True)
