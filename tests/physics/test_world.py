"""The World's API, its clock and goal latching, and bit-for-bit determinism."""

from __future__ import annotations

import hashlib
import math
import subprocess
import sys

import numpy as np
import pymunk
import pytest

import mirosot_sim.physics.robot as robot_module
import mirosot_sim.physics.world as world_module
from mirosot_sim.config import default_config
from mirosot_sim.physics import Snapshot, World
from mirosot_sim.physics.bodyio import BodyIO
from mirosot_sim.teams import robot_ids

ROBOT_IDS = robot_ids(3)

CONFIG = default_config()
N = len(ROBOT_IDS)


def test_robots_by_id_in_canonical_order() -> None:
    world = World(CONFIG, ["away1", "home2"])
    assert world.robot_ids == ("home2", "away1")
    s = world.snapshot()
    assert s.robot_ids == ("home2", "away1")
    assert s.robot_pose.shape == (2, 3) and s.robot_velocity.shape == (2, 3)
    assert s.wheel_speed.shape == (2, 2) and s.wheel_slip.shape == (2, 2, 2)
    assert s.ball_position.shape == (2,) and s.ball_velocity.shape == (2,)
    with pytest.raises(ValueError, match="robot ids"):
        World(CONFIG, ["home1", "striker"])
    with pytest.raises(ValueError, match="robot ids"):
        World(CONFIG, ["home1", "home1"])
    with pytest.raises(ValueError, match=r"\(2, 2\)"):
        world.set_wheel_targets(np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"\(2, 2\)"):
        world.set_motor_commands(np.zeros(2))


def test_default_start_and_placement() -> None:
    world = World(CONFIG)
    s = world.snapshot()
    assert s.robot_ids == ROBOT_IDS
    assert s.robot_pose[s.index("home1")].tolist() == [-0.6, 0.0, 0.0]
    assert s.robot_pose[s.index("away1")].tolist() == [0.6, 0.0, math.pi]
    assert s.ball_position.tolist() == [0.0, 0.0] and s.t_s == 0.0
    world.place_robot("home3", 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    world.place_ball(-0.1, -0.2, 0.7, 0.8)
    s = world.snapshot()
    i = s.index("home3")
    assert s.robot_pose[i].tolist() == [0.1, 0.2, 0.3]
    assert s.robot_velocity[i].tolist() == [0.4, 0.5, 0.6]
    v = 0.4 * math.cos(0.3) + 0.5 * math.sin(0.3)
    assert s.wheel_speed[i] == pytest.approx([v - 0.6 * 0.033, v + 0.6 * 0.033])
    assert s.wheel_slip[i, :, 0] == pytest.approx([0.0, 0.0], abs=1e-15)
    assert s.wheel_slip[i, 0, 1] == pytest.approx(-0.4 * math.sin(0.3) + 0.5 * math.cos(0.3))
    assert s.ball_position.tolist() == [-0.1, -0.2] and s.ball_velocity.tolist() == [0.7, 0.8]


def test_snapshot_is_a_read_only_copy() -> None:
    world = World(CONFIG, ["home1"])
    s = world.snapshot()
    with pytest.raises(ValueError, match="read-only"):
        s.robot_pose[0, 0] = 1.0
    world.place_robot("home1", 0.3, 0.0, 0.0)
    assert s.robot_pose[0, 0] == -0.6


def test_clock_counts_physics_steps() -> None:
    world = World(CONFIG, ["home1"])
    for _ in range(7):
        world.step_tick()
    world.step()
    assert world.steps == 7 * CONFIG.physics.substeps + 1
    assert world.time_s == world.steps / CONFIG.physics.physics_rate_hz
    assert world.snapshot().t_s == world.time_s


@pytest.mark.parametrize("side", [1, -1])
def test_goal_is_reported_by_the_tick_in_which_the_ball_is_first_wholly_in(side: int) -> None:
    world = World(CONFIG, [])
    hl, r = world.field.half_length, world.ball.radius
    # At 1.2 m/s the ball covers 1.97 cm in a tick (4 substeps of 0.49 cm): from 1.5 cm short of
    # wholly in, it is in at the tick's last substep; from 2.5 cm short, in the next tick's.
    world.place_ball(side * (hl + r - 0.015), 0.0, side * 1.2, 0.0)
    assert world.step_tick() == side
    world.place_ball(side * (hl + r - 0.025), 0.0, side * 1.2, 0.0)
    assert world.step_tick() == 0
    assert world.step_tick() == side
    for y in (0.215, -0.205):  # beside the post, and onto it from outside: no goal
        world.place_ball(side * (hl - 0.05), y, side * 3.0, 0.0)
        assert all(world.step_tick() == 0 for _ in range(30))


def test_robot_robot_collisions_are_counted() -> None:
    world = World(CONFIG, ["home1", "away1"])
    world.place_ball(0.0, 0.5)
    world.place_robot("home1", -0.2, 0.0, 0.0, vx=1.0)
    world.place_robot("away1", 0.2, 0.0, math.pi, vx=-1.0)
    world.set_wheel_targets([[0.5, 0.5], [0.5, 0.5]])
    for _ in range(60):
        world.step_tick()
    bumps = world.robot_collisions
    assert bumps >= 1  # they met (and bounced: restitution 0.4)
    assert world.snapshot().robot_collisions == bumps
    for _ in range(60):  # now pushing against each other: one contact, no new ones
        world.step_tick()
    assert world.robot_collisions == bumps


def _run(world: World, seed: int, ticks: int) -> list[Snapshot]:
    rng = np.random.default_rng(seed)
    out = []
    world.place_ball(0.05, 0.02, 2.0, 1.5)
    for k in range(ticks):
        if k % 20 == 10:
            world.set_motor_commands(rng.uniform(-1, 1, (len(world.robot_ids), 2)))
        else:
            world.set_wheel_targets(rng.uniform(-2.5, 2.5, (len(world.robot_ids), 2)))
        world.step_tick()
        out.append(world.snapshot())
    return out


def _digest(snaps: list[Snapshot]) -> str:
    h = hashlib.blake2b(digest_size=16)
    for s in snaps:
        h.update(np.float64(s.t_s).tobytes())
        for a in (s.robot_pose, s.robot_velocity, s.wheel_speed, s.wheel_slip):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(s.ball_position.tobytes() + s.ball_velocity.tobytes())
    return h.hexdigest()


def test_same_config_and_commands_give_bit_identical_snapshots() -> None:
    first = _run(World(CONFIG), seed=5, ticks=240)
    second = _run(World(CONFIG), seed=5, ticks=240)
    for a, b in zip(first, second, strict=True):
        assert a.t_s == b.t_s
        for name in ("robot_pose", "robot_velocity", "wheel_speed", "wheel_slip"):
            assert np.array_equal(getattr(a, name), getattr(b, name))
        assert np.array_equal(a.ball_position, b.ball_position)
        assert np.array_equal(a.ball_velocity, b.ball_velocity)
    assert first[-1].robot_pose.tolist() != first[0].robot_pose.tolist()  # things did move
    different = _run(World(CONFIG), seed=6, ticks=240)
    assert _digest(different) != _digest(first)


def test_a_fresh_process_gives_the_same_bits() -> None:
    """No memory addresses, hash seeds or clocks leak in: another interpreter agrees."""
    code = (
        "from tests.physics.test_world import _digest, _run, CONFIG; "
        "from mirosot_sim.physics import World; "
        "print(_digest(_run(World(CONFIG), seed=5, ticks=120)))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert out.stdout.strip() == _digest(_run(World(CONFIG), seed=5, ticks=120))


def test_fast_state_io_matches_pymunk_batch_public_functions(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    fast = World(CONFIG)
    assert fast._io.fast  # the fast path is in use on the pinned pymunk
    monkeypatch.setattr(
        world_module, "BodyIO", lambda space, state: BodyIO(space, state, fast=False)
    )
    public = World(CONFIG)
    assert not public._io.fast
    assert _digest(_run(fast, seed=1, ticks=60)) == _digest(_run(public, seed=1, ticks=60))


def test_fast_space_step_matches_pymunk_space_step(monkeypatch: pytest.MonkeyPatch) -> None:
    fast = World(CONFIG)
    assert fast._space_step != fast.space.step  # the direct C step is in use on pinned pymunk
    monkeypatch.setattr(world_module, "space_stepper", lambda io: io.space.step)
    public = World(CONFIG)
    assert _digest(_run(fast, seed=2, ticks=120)) == _digest(_run(public, seed=2, ticks=120))


def test_fast_space_step_still_runs_what_a_callback_deferred() -> None:
    world = World(CONFIG)
    ran: list[str] = []
    world.space.add_post_step_callback(lambda space, key: ran.append(key), "later")
    world.step()
    assert ran == ["later"]


@pytest.mark.parametrize("when", ["before a step", "in a callback"])
def test_a_body_added_to_a_world_is_refused_not_written_past_its_rows(when: str) -> None:
    """The state rows are the memory chipmunk reads and writes: a body added to the space
    (which the world's methods never do) is an error before any row is read or written."""
    world = World(CONFIG)
    before = world.snapshot()
    extra = pymunk.Body(1.0, 1.0)
    if when == "before a step":
        world.space.add(extra)
    else:
        world.space.add_post_step_callback(lambda space, key: space.add(extra), "add")
    with pytest.raises(RuntimeError, match="bodies are fixed"):
        world.step()
    assert world.snapshot().robot_pose.shape == before.robot_pose.shape


def test_clip_ufunc_matches_minimum_then_maximum() -> None:
    clip = robot_module.clip_function()
    assert isinstance(clip, np.ufunc)  # numpy's clip ufunc is in use on this numpy
    x = np.random.default_rng(0).normal(0.0, 2.0, (2, 6))
    low, high = np.full((2, 6), -1.0), np.ones((2, 6))
    want = robot_module._clip_min_max(x, low, high, out=np.empty((2, 6)))
    assert clip(x, low, high, out=np.empty((2, 6))).tobytes() == want.tobytes()
