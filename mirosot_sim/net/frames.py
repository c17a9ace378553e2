"""The vision datagram of a camera tick: what the teams' software sees (field frame, SI units).

Two vision models (:mod:`mirosot_sim.net.vision_models`). ``exact`` (the default, FIRASim's
frame with its noise and vanishing off): every robot and the ball in every frame, the exact
state of the last physics step. ``camera``: positions and headings as the match's camera
delivers them, with the configured noise, latency and dropouts (an object not detected in the
frame is left out: a robot from its colour's list, the ball from the frame), velocities from
the match's filtered estimate (a camera measures no velocity; the estimate is what the
scenario teams use too).

Both send headings wrapped to (-pi, pi] and the ball's ``z`` as its radius (the height of its
centre resting on the floor, as FIRASim sends it): a ball at the centre spot is never a message
of zero fields, which proto3-style JSON decoders would drop.

A :class:`FrameWriter` serves one match: what never changes in it (each robot's colour, number
and the bytes that start it, the field's size) is worked out once, and each tick costs one
``struct.pack`` per robot (:mod:`mirosot_sim.net.vision_wire`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from mirosot_sim.errors import InputError
from mirosot_sim.geometry import wrap_heading
from mirosot_sim.net import vision_wire
from mirosot_sim.net.codec import MAX_DATAGRAM_BYTES
from mirosot_sim.net.colours import BLUE, Colours
from mirosot_sim.teams import AWAY, HOME, team_of

if TYPE_CHECKING:
    from mirosot_sim.config.schema import FieldConfig
    from mirosot_sim.physics.snapshot import Snapshot
    from mirosot_sim.vision import Estimate
    from mirosot_sim.vision.camera import Detections

_isfinite = math.isfinite


class FrameWriter:
    """The ``Environment`` datagrams of one match's robots (``robot_ids``, the snapshot's order)
    with ``colours`` on ``field``. Too many robots for the league's datagram is an InputError
    at ``robots_per_team`` of ``source`` (the scenario)."""

    def __init__(
        self,
        robot_ids: Sequence[str],
        colours: Colours,
        field: FieldConfig,
        ball_radius_m: float = 0.0,
        *,
        source: str = "",
    ) -> None:
        self.ball_z = ball_radius_m
        self.robot_ids = tuple(robot_ids)
        blue = [colours.colour_of(team_of(rid)) == BLUE for rid in self.robot_ids]
        self._heads = [
            vision_wire.robot_head(
                vision_wire.ROBOTS_BLUE if is_blue else vision_wire.ROBOTS_YELLOW,
                Colours.number(rid),
            )
            for rid, is_blue in zip(self.robot_ids, blue, strict=True)
        ]
        self._blue = blue
        self._field = vision_wire.field_part(field)
        self._home_blue = colours.colour_of(HOME) == BLUE
        # every number is a fixed-size double: the fullest frame's size is known now
        full = [vision_wire.ball(0.0, 0.0, 0.0, 0.0)]
        full += [vision_wire.robot(h, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) for h in self._heads]
        size = len(vision_wire.environment(1 << 31, full, self._field, 99, 99))
        if size >= MAX_DATAGRAM_BYTES:
            each = len(full[-1]) if len(full) > 1 else 1
            most = (MAX_DATAGRAM_BYTES - 1 - (size - each * len(self._heads))) // each
            raise InputError(
                f"{len(self.robot_ids)} robots make a vision datagram of {size} bytes; the "
                f"league's clients read at most {MAX_DATAGRAM_BYTES - 1}: serve plays at most "
                f"{most // 2} robots a side",
                source=source,
                key="robots_per_team",
            )

    def camera(
        self, step: int, detections: Detections, estimate: Estimate, score: dict[str, int]
    ) -> bytes:
        """The frame of the camera's ``detections`` (robots and ball not detected left out),
        velocities from ``estimate``."""
        self._check(detections.robot_ids)
        velocities = estimate.robot_velocity.tolist()
        yellow: list[bytes] = []
        blue: list[bytes] = []
        robot, heads, is_blue = vision_wire.robot, self._heads, self._blue
        poses = detections.robot_pose.tolist()
        for k, seen in enumerate(detections.robot_seen.tolist()):
            x, y, theta = poses[k]
            if seen and _isfinite(x) and _isfinite(y) and _isfinite(theta):
                vx, vy, omega = velocities[k]
                theta = wrap_heading(theta)
                (blue if is_blue[k] else yellow).append(robot(heads[k], x, y, theta, vx, vy, omega))
        parts = yellow
        if detections.ball_seen:
            bx, by = detections.ball_position.tolist()
            bvx, bvy = estimate.ball_velocity.tolist()
            parts = [vision_wire.ball(bx, by, bvx, bvy, self.ball_z), *yellow]
        parts += blue
        return self._environment(step, parts, score)

    def truth(self, step: int, snapshot: Snapshot, score: dict[str, int]) -> bytes:
        """The ``exact`` frame of the state in ``snapshot``: every robot and the ball."""
        self._check(snapshot.robot_ids)
        yellow: list[bytes] = []
        blue: list[bytes] = []
        robot, heads, is_blue = vision_wire.robot, self._heads, self._blue
        velocities = snapshot.robot_velocity.tolist()
        for k, (x, y, theta) in enumerate(snapshot.robot_pose.tolist()):
            vx, vy, omega = velocities[k]
            theta = wrap_heading(theta)
            (blue if is_blue[k] else yellow).append(robot(heads[k], x, y, theta, vx, vy, omega))
        bx, by = snapshot.ball_position.tolist()
        bvx, bvy = snapshot.ball_velocity.tolist()
        ball = vision_wire.ball(bx, by, bvx, bvy, self.ball_z)
        return self._environment(step, [ball, *yellow, *blue], score)

    def _check(self, robot_ids: tuple[str, ...]) -> None:
        # the match's robots never change: our own invariant
        assert robot_ids == self.robot_ids, (robot_ids, self.robot_ids)

    def _environment(self, step: int, parts: list[bytes], score: dict[str, int]) -> bytes:
        home, away = score[HOME], score[AWAY]
        blue, yellow = (home, away) if self._home_blue else (away, home)
        data = vision_wire.environment(step, parts, self._field, blue, yellow)
        assert len(data) < MAX_DATAGRAM_BYTES, len(data)  # checked for the fullest frame above
        return data
