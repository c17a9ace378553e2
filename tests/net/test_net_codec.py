"""Decoding what clients send: commands, replacements, placements, and the rejected kinds."""

from __future__ import annotations

import io
import math

import pytest
import wire

from mirosot_sim.net import codec
from mirosot_sim.net.codec import Rejected
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.rejections import Rejections


def _packet(**wheels: tuple[float, float]) -> bytes:
    packet = wire.Packet()
    for key, (left, right) in wheels.items():
        packet.cmd.robot_commands.add(
            id=int(key[1:]), yellowteam=key[0] == "y", wheel_left=left, wheel_right=right
        )
    return bytes(packet.SerializeToString())


def test_wheel_commands_decode_with_colour_and_number() -> None:
    decoded = codec.decode_packet(_packet(b0=(1.0, -2.0), y2=(3.0, 4.0)))
    assert not isinstance(decoded, Rejected)
    assert decoded.commands == (
        codec.WheelCommand(False, 0, 1.0, -2.0),
        codec.WheelCommand(True, 2, 3.0, 4.0),
    )
    assert decoded.rejected == () and not decoded.has_replacement


def test_non_finite_wheel_speeds_are_rejected_one_by_one() -> None:
    decoded = codec.decode_packet(_packet(b0=(math.nan, 0.0), b1=(1.0, 1.0), b2=(0.0, -math.inf)))
    assert not isinstance(decoded, Rejected)
    assert [c.number for c in decoded.commands] == [1]
    assert [r.reason for r in decoded.rejected] == ["non_finite", "non_finite"]


@pytest.mark.parametrize(
    ("data", "reason"),
    [
        (b"\xff\xff\xff", "malformed"),
        (b"", "malformed"),  # no field at all
        (b"\x50\x01", "malformed"),  # a field Packet does not have
        (b"\x0a\x00" + bytes(1100), "oversized"),
    ],
)
def test_bad_datagrams_are_rejected(data: bytes, reason: str) -> None:
    result = codec.decode_packet(data)
    assert isinstance(result, Rejected) and result.reason == reason


def test_replacement_and_placement_decode() -> None:
    packet = wire.Packet()
    robot = packet.replace.robots.add(yellowteam=True, turnon=True)
    robot.position.robot_id, robot.position.x, robot.position.y = 1, 0.2, -0.3
    robot.position.orientation = 90.0  # degrees, as FIRASim reads a replacement
    packet.replace.ball.x, packet.replace.ball.vy = 0.1, -0.5
    decoded = codec.decode_packet(packet.SerializeToString())
    assert not isinstance(decoded, Rejected)
    assert decoded.robots == (codec.RobotPlace(True, 1, 0.2, -0.3, math.pi / 2),)
    assert decoded.ball == codec.BallPlace(0.1, 0.0, 0.0, -0.5)
    assert decoded.has_replacement

    placement = wire.RefPlacement()
    placement.world.teamColor = wire.YELLOW
    placement.world.robots.add(robot_id=2, x=-0.1, y=0.2, orientation=180.0)  # degrees
    placed = codec.decode_placement(placement.SerializeToString())
    assert not isinstance(placed, Rejected)
    assert placed.colour == "yellow"
    assert placed.robots == (codec.RobotPlace(True, 2, -0.1, 0.2, math.pi),)


def test_referee_commands_carry_foul_colour_quadrant_half() -> None:
    data = codec.encode_referee("FREE_BALL", None, 12.5, 2, codec.QUADRANT_OF_QUARTER[(-1, -1)])
    command = wire.RefCommand.FromString(data)
    assert wire.FOUL_NAME[command.foul] == "FREE_BALL"
    assert (command.teamcolor, command.foulQuadrant, command.gameHalf) == (wire.NONE, 3, 2)
    assert command.timestamp == 12.5
    kickoff = wire.RefCommand.FromString(codec.encode_referee("KICKOFF", "yellow", 0.0, 1))
    assert (kickoff.foul, kickoff.teamcolor, kickoff.gameHalf) == (4, wire.YELLOW, 1)


def test_quadrants_count_counter_clockwise_from_plus_x_plus_y() -> None:
    assert codec.QUADRANT_OF_QUARTER == {(1, 1): 1, (-1, 1): 2, (-1, -1): 3, (1, -1): 4}


def test_colours_map_teams_and_robot_numbers() -> None:
    blue_home, yellow_home = Colours("blue"), Colours("yellow")
    assert blue_home.colour_of("home") == "blue" and blue_home.colour_of("away") == "yellow"
    assert yellow_home.team_of("blue") == "away" and yellow_home.team_of_yellow(True) == "home"
    assert Colours.robot_id("away", 0) == "away1" and Colours.number("home3") == 2
    with pytest.raises(ValueError):
        Colours("red")


def test_rejection_warnings_are_rate_limited_to_one_line_per_interval() -> None:
    now = [0.0]
    stream = io.StringIO()
    rejections = Rejections(stream=stream, interval_s=1.0, clock=lambda: now[0])
    for k in range(50):
        now[0] = 0.1 * k  # 5 s of a datagram every 0.1 s
        rejections.add("malformed")
    lines = stream.getvalue().splitlines()
    assert len(lines) == 5  # at 0, 1.0, 2.0, 3.0, 4.0 s (give or take a float)
    assert lines[0] == "mirosot-sim serve: ignored malformed"
    assert "ignored since the last warning" in lines[1]
    assert rejections.counts["malformed"] == 50 and rejections.total == 50
