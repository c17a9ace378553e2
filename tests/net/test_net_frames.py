"""The vision datagram's content: the camera's frame (dropouts left out) or the exact state, and its
bytes: exactly what protobuf's own serialiser makes of the same values."""

from __future__ import annotations

import math

import numpy as np
import pytest
import wire

from mirosot_sim.errors import InputError
from mirosot_sim.net import vision_wire
from mirosot_sim.net.colours import Colours
from mirosot_sim.net.frames import FrameWriter
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.teams import robot_ids
from mirosot_sim.testing import config_with, snapshot
from mirosot_sim.vision.camera import Detections
from mirosot_sim.vision.estimate import Estimate

IDS = ("home1", "home2", "home3", "away1", "away2", "away3")


def _detections(seen: list[bool], ball_seen: bool) -> tuple[Detections, Estimate]:
    pose = np.array([[0.1 * k, -0.1 * k, 0.5] for k in range(6)])
    for k, s in enumerate(seen):
        if not s:
            pose[k] = math.nan
    ball = np.array([0.25, -0.125]) if ball_seen else np.array([math.nan, math.nan])
    detections = Detections(0.5, 0.45, IDS, pose, np.array(seen), ball, ball_seen)
    velocity = np.array([[1.0, 2.0, 3.0]] * 6)
    estimate = Estimate(0.5, IDS, np.zeros((6, 3)), velocity, np.zeros(2), np.array([0.4, 0.0]))
    return detections, estimate


def test_the_camera_frame_leaves_out_what_was_not_detected(config) -> None:  # type: ignore[no-untyped-def]
    detections, estimate = _detections([True, True, True, True, False, True], False)
    writer = FrameWriter(IDS, Colours("yellow"), config.field)
    env = wire.Environment.FromString(
        writer.camera(9, detections, estimate, {"home": 1, "away": 0})
    )
    assert [r.robot_id for r in env.frame.robots_yellow] == [0, 1, 2]  # home plays yellow
    assert [r.robot_id for r in env.frame.robots_blue] == [0, 2]  # away2 dropped
    away3 = env.frame.robots_blue[1]  # number 2 of its colour
    assert (away3.x, away3.y, away3.orientation) == (0.5, -0.5, 0.5)
    assert (away3.vx, away3.vy, away3.vorientation) == (1.0, 2.0, 3.0)
    assert not env.frame.HasField("ball")
    assert (env.goals_yellow, env.goals_blue, env.step) == (1, 0, 9)


def _reference(
    step: int,
    rows: list[tuple[bool, tuple[float, ...]]],
    ball: tuple[float, float, float, float] | None,
    field: tuple[float, float, float, float],
    goals: tuple[int, int],
) -> bytes:
    """The same frame built as protobuf objects of the protocol tables and serialised."""
    env = wire.Environment(step=step, goals_blue=goals[0], goals_yellow=goals[1])
    frame = env.frame
    if ball is not None:
        frame.ball.x, frame.ball.y, frame.ball.vx, frame.ball.vy = ball
        frame.ball.z = frame.ball.vz = 0.0
    for blue, (number, x, y, theta, vx, vy, omega) in rows:
        robots = frame.robots_blue if blue else frame.robots_yellow
        robots.add(
            robot_id=int(number), x=x, y=y, orientation=theta, vx=vx, vy=vy, vorientation=omega
        )
    env.field.width, env.field.length, env.field.goal_width, env.field.goal_depth = field
    return bytes(env.SerializeToString())


@pytest.mark.parametrize(
    ("seen", "ball_seen", "home_colour", "step", "score"),
    [
        ([True] * 6, True, "blue", 0, {"home": 0, "away": 0}),
        ([True] * 6, True, "yellow", 18000, {"home": 3, "away": 200}),  # varints of 2, 3 bytes
        ([False, True, True, True, False, True], False, "blue", 127, {"home": 1, "away": 0}),
        ([False] * 6, False, "yellow", 128, {"home": 0, "away": 1}),  # nothing seen: no frame
    ],
)
def test_frame_bytes_are_what_protobuf_serialises(  # type: ignore[no-untyped-def]
    config, seen: list[bool], ball_seen: bool, home_colour: str, step: int, score: dict[str, int]
) -> None:
    detections, estimate = _detections(seen, ball_seen)
    colours = Colours(home_colour)
    data = FrameWriter(IDS, colours, config.field).camera(step, detections, estimate, score)
    home_blue = home_colour == "blue"
    rows = [
        (
            (rid.startswith("home")) == home_blue,
            (Colours.number(rid), 0.1 * k, -0.1 * k, 0.5, 1.0, 2.0, 3.0),
        )
        for k, rid in enumerate(IDS)
        if seen[k]
    ]
    f = config.field
    goals = (score["home"], score["away"]) if home_blue else (score["away"], score["home"])
    ball = (0.25, -0.125, 0.4, 0.0) if ball_seen else None
    sizes = (f.width_m, f.length_m, f.goal_width_m, f.goal_depth_m)
    assert data == _reference(step, rows, ball, sizes, goals)
    assert len(data) < 1024


def test_the_exact_frame_has_every_robot_and_the_ball_exactly(config) -> None:  # type: ignore[no-untyped-def]
    pose = np.array([[0.1 * k, 0.2, -math.pi + k] for k in range(6)])
    velocity = np.array([[-0.5, 0.25 * k, 7.0] for k in range(6)])
    wheels = np.zeros((6, 2))
    ball, ball_velocity = np.array([0.3, -0.2]), np.array([-1.5, 0.75])
    zeros = np.zeros((6, 2, 2))
    snapshot = Snapshot(1.25, IDS, pose, velocity, wheels, zeros, zeros, ball, ball_velocity)
    writer = FrameWriter(IDS, Colours(), config.field, 0.02135)
    env = wire.Environment.FromString(writer.truth(75, snapshot, {"home": 0, "away": 0}))
    home3 = env.frame.robots_blue[2]
    assert (home3.robot_id, home3.x, home3.orientation, home3.vy) == (2, 0.2, -math.pi + 2, 0.5)
    assert [r.robot_id for r in env.frame.robots_yellow] == [0, 1, 2]
    assert (env.frame.ball.x, env.frame.ball.vy, env.frame.ball.z) == (0.3, 0.75, 0.02135)


@pytest.mark.parametrize("theta", [0.0, math.pi, -math.pi, 3 * math.pi, 988.7, -21.64, 1e-9])
def test_headings_go_out_wrapped_to_minus_pi_to_pi(config, theta: float) -> None:  # type: ignore[no-untyped-def]
    pose = np.array([[0.0, 0.0, theta]] * 6)
    zeros = np.zeros((6, 2, 2))
    snapshot = Snapshot(
        0.0, IDS, pose, np.zeros((6, 3)), np.zeros((6, 2)), zeros, zeros, np.zeros(2), np.zeros(2)
    )
    writer = FrameWriter(IDS, Colours(), config.field, 0.02135)
    env = wire.Environment.FromString(writer.truth(0, snapshot, {"home": 0, "away": 0}))
    for r in [*env.frame.robots_blue, *env.frame.robots_yellow]:
        assert -math.pi < r.orientation <= math.pi
        assert math.cos(r.orientation) == pytest.approx(math.cos(theta), abs=1e-9)
        assert math.sin(r.orientation) == pytest.approx(math.sin(theta), abs=1e-9)
    # a ball at rest on the centre spot is not a message of zero fields
    assert env.frame.HasField("ball") and env.frame.ball.z == 0.02135


def test_tags_and_varints() -> None:
    assert vision_wire.varint(0) == b"\x00" and vision_wire.varint(127) == b"\x7f"
    assert vision_wire.varint(300) == b"\xac\x02"  # the protobuf documentation's example
    assert vision_wire.varint(2**32 - 1) == b"\xff\xff\xff\xff\x0f"
    assert vision_wire.ROBOTS_BLUE == 3 << 3 | 2 and vision_wire.ROBOTS_YELLOW == 2 << 3 | 2
    assert vision_wire.robot_head(vision_wire.ROBOTS_BLUE, 1) == bytes([0x1A, 56, 0x08, 1])


def test_a_middle_league_frame_numbers_five_a_colour_and_gives_its_field() -> None:
    config = config_with("league: middle")
    ids = robot_ids(5)
    poses = {rid: (0.05 * k - 0.5, 0.02 * k, 0.0) for k, rid in enumerate(ids)}
    writer = FrameWriter(ids, Colours("blue"), config.field)
    env = wire.Environment.FromString(writer.truth(3, snapshot(poses), {"home": 0, "away": 0}))
    assert [r.robot_id for r in env.frame.robots_blue] == list(range(5))  # home plays blue
    assert [r.robot_id for r in env.frame.robots_yellow] == list(range(5))
    home5 = env.frame.robots_blue[4]
    assert (home5.x, home5.y) == pytest.approx(poses["home5"][:2])
    assert (env.field.length, env.field.width) == pytest.approx((2.2, 1.8))


def test_a_team_too_big_for_the_leagues_datagram_is_an_input_error() -> None:
    config = config_with("robots_per_team: 11")
    with pytest.raises(InputError, match="clients read at most 1023: serve plays at most 7"):
        FrameWriter(robot_ids(11), Colours("blue"), config.field, source="big.yaml")
    FrameWriter(robot_ids(7), Colours("blue"), config.field)  # 14 robots fit
