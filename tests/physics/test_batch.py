"""A batch of worlds against as many lone worlds, bit for bit.

B worlds of a :class:`WorldBatch` get different random commands (set-points and direct motor
commands), placements mid-way, a renew and masks; B lone :class:`World` objects get the same,
and every snapshot of every active slot must be the lone world's in every bit. The wheel
model's numpy calls are also held to a bank of one on random data for many batch sizes and
robot counts: none of their bits may depend on how many worlds share the calls.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mirosot_sim.config import default_config
from mirosot_sim.config.schema import Config
from mirosot_sim.physics import Snapshot, World
from mirosot_sim.physics.batch import WorldBatch
from mirosot_sim.physics.robot import WheelBank
from mirosot_sim.physics.world import NonFiniteError

CONFIG = default_config()
FIELDS = (
    "robot_pose",
    "robot_velocity",
    "wheel_speed",
    "wheel_slip",
    "wheel_force_xy",
    "ball_position",
    "ball_velocity",
)


def _same(a: Snapshot, b: Snapshot) -> bool:
    arrays = all(getattr(a, f).tobytes() == getattr(b, f).tobytes() for f in FIELDS)
    shapes = all(getattr(a, f).shape == getattr(b, f).shape for f in FIELDS)
    scalars = (a.t_s, a.robot_ids, a.last_touch, a.robot_collisions) == (
        b.t_s,
        b.robot_ids,
        b.last_touch,
        b.robot_collisions,
    )
    return arrays and shapes and scalars


class Script:
    """One slot's random commands and placements, the same for its batch and lone worlds."""

    def __init__(self, seed: int, n: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.n = n

    def act(self, tick: int, worlds: tuple[World, World]) -> None:
        rng, n = self.rng, self.n
        kind = rng.random()
        if kind < 0.08:
            u = rng.uniform(-1.3, 1.3, (n, 2))
            for w in worlds:
                w.set_motor_commands(u)
        elif kind < 0.5:
            t = rng.uniform(-2.5, 2.5, (n, 2))
            for w in worlds:
                w.set_wheel_targets(t)
        if rng.random() < 0.04:  # a kick of the ball from where it is
            x, y = rng.uniform(-0.5, 0.5, 2)
            vx, vy = rng.uniform(-3.0, 3.0, 2)
            for w in worlds:
                w.place_ball(float(x), float(y), float(vx), float(vy))
        if n and rng.random() < 0.03:  # a robot put somewhere, moving
            i = int(rng.integers(n))
            pose = rng.uniform(-0.6, 0.6, 6)
            for w in worlds:
                w.place_robot(w.robot_ids[i], *(float(p) for p in pose))
        if rng.random() < 0.02:
            for w in worlds:
                w.forget_touch()


def _play(
    config: Config, robot_ids: list[str] | None, size: int, ticks: int, seed: int
) -> dict[str, int]:
    """Play a batch and lone worlds side by side; return counts of what happened."""
    batch = WorldBatch(config, robot_ids, size)
    lone = [World(config, robot_ids) for _ in range(size)]
    n = len(batch.robot_ids)
    scripts = [Script(seed * 100 + b, n) for b in range(size)]
    rng = np.random.default_rng(seed)
    seen = {"compared": 0, "collisions": 0, "touches": 0, "goals": 0, "renewed": 0}
    for tick in range(ticks):
        if tick in (ticks // 3, 2 * ticks // 3):  # a slot's match starts again
            b = int(rng.integers(size))
            batch.renew(b)
            lone[b] = World(config, robot_ids)
            seen["renewed"] += 1
            assert _same(batch.worlds[b].snapshot(), lone[b].snapshot())
        for b in range(size):
            scripts[b].act(tick, (batch.worlds[b], lone[b]))
        active = [bool(a) for a in rng.random(size) < 0.8]
        if tick % 7 == 3:  # one world stepped on its own through its World API
            b = int(rng.integers(size))
            active = [k == b for k in range(size)]
            goals = [0] * size
            goals[b] = batch.worlds[b].step_tick()
        else:
            goals = batch.step_tick(None if tick % 5 == 0 else active)
            if tick % 5 == 0:
                active = [True] * size
        snaps = batch.snapshots(active)
        for b in range(size):
            if not active[b]:
                assert snaps[b] is None and goals[b] == 0
                continue
            goal = lone[b].step_tick()
            assert goals[b] == goal, (tick, b)
            got = snaps[b]
            assert got is not None
            assert _same(got, lone[b].snapshot()), (tick, b)
            assert _same(batch.worlds[b].snapshot(), got)
            seen["compared"] += 1
            seen["goals"] += goal != 0
        if tick % 50 == 49:  # every slot, active or not, still equals its lone world
            for b in range(size):
                assert _same(batch.worlds[b].snapshot(), lone[b].snapshot()), (tick, b)
                assert batch.worlds[b].steps == lone[b].steps
    for b in range(size):
        seen["collisions"] += lone[b].robot_collisions
        seen["touches"] += lone[b].last_touch is not None
    return seen


def test_a_batch_equals_lone_worlds_bit_for_bit() -> None:
    seen = _play(CONFIG, None, size=6, ticks=300, seed=1)
    assert seen["compared"] > 6 * 300 * 0.6
    assert seen["renewed"] == 2
    assert seen["collisions"] > 0  # the robots pushed each other
    assert seen["touches"] > 0  # and hit the ball


def test_a_batch_of_single_robot_worlds_equals_lone_worlds() -> None:
    """One robot in a world of one: the work array's spare column keeps the products' path."""
    seen = _play(CONFIG, ["home1"], size=3, ticks=120, seed=2)
    assert seen["compared"] > 0


def test_a_batch_of_empty_worlds_steps_the_ball() -> None:
    batch = WorldBatch(CONFIG, [], 2)
    batch.worlds[1].place_ball(0.0, 0.0, 1.0, 0.0)
    batch.step_tick()
    snaps = batch.snapshots()
    assert snaps[0] is not None and snaps[1] is not None
    assert snaps[0].ball_velocity.tolist() == [0.0, 0.0]
    assert snaps[1].ball_velocity[0] > 0.9


def test_a_renewed_slot_is_a_new_world_in_every_bit() -> None:
    """Contacts' warm-start caches do not carry over: the slot's next ticks are a new world's."""
    batch = WorldBatch(CONFIG, None, 2)
    for w in batch.worlds:
        w.place_ball(-0.6, 0.0, -2.0, 0.0)  # into home1 and the wall: contacts cached
        w.set_wheel_targets(np.full((6, 2), 1.5))
    for _ in range(30):
        batch.step_tick()
    batch.renew(0)
    fresh = World(CONFIG)
    for _ in range(60):
        for w in (batch.worlds[0], fresh):
            w.set_wheel_targets(np.full((6, 2), 0.8))
        batch.step_tick()
        fresh.step_tick()
        assert _same(batch.worlds[0].snapshot(), fresh.snapshot())


def test_snapshots_are_read_only_and_not_overwritten_by_later_steps() -> None:
    batch = WorldBatch(CONFIG, None, 3)
    for w in batch.worlds:
        w.set_wheel_targets(np.full((6, 2), 1.0))
    batch.step_tick()
    snaps = batch.snapshots()
    kept = [{f: getattr(s, f).copy() for f in FIELDS} for s in snaps if s is not None]
    batch.step_tick()
    batch.snapshots()
    for s, k in zip(snaps, kept, strict=True):
        assert s is not None
        for f in FIELDS:
            assert getattr(s, f).tobytes() == k[f].tobytes()
            with pytest.raises(ValueError):
                getattr(s, f)[...] = 0.0


def test_an_inactive_slot_is_untouched() -> None:
    batch = WorldBatch(CONFIG, None, 3)
    for w in batch.worlds:
        w.set_wheel_targets(np.full((6, 2), 1.2))
    batch.step_tick()
    state, wheels = batch.state[1].copy(), batch.wheels.z.copy()
    cols = batch.wheels.columns_of(1)
    assert batch.step_tick([True, False, True]) == [0, 0, 0]
    assert batch.state[1].tobytes() == state.tobytes()
    assert batch.wheels.z[:, cols].tobytes() == wheels[:, cols].tobytes()
    assert batch.worlds[1].steps == CONFIG.physics.substeps
    assert batch.worlds[0].steps == 2 * CONFIG.physics.substeps
    state = batch.state.copy()
    assert batch.step_tick([False] * 3) == [0, 0, 0]
    assert batch.snapshots([False] * 3) == [None, None, None]
    assert batch.state.tobytes() == state.tobytes()


def test_bad_masks_and_sizes_are_refused() -> None:
    with pytest.raises(ValueError, match="one world or more"):
        WorldBatch(CONFIG, None, 0)
    batch = WorldBatch(CONFIG, None, 2)
    with pytest.raises(ValueError, match="2 entries"):
        batch.step_tick([True])
    with pytest.raises(ValueError, match="2 entries"):
        batch.snapshots([True, True, False])


@pytest.mark.parametrize("robots", [1, 2, 6, 22])
def test_the_wheel_model_s_bits_do_not_depend_on_the_batch_size(robots: int) -> None:
    """Random state rows and wheels (signed zeros included) through the bank's substep and its
    snapshot rows, B worlds at once against each world in a bank of one."""
    per_team = max(3, (robots + 1) // 2)
    config = dataclasses.replace(CONFIG, robots_per_team=per_team)
    rng = np.random.default_rng(robots)

    def noise(shape: tuple[int, ...]) -> np.ndarray:
        a = rng.normal(0.0, 1.5, shape)
        r = rng.random(shape)
        a[r < 0.03] = 0.0
        a[(r >= 0.03) & (r < 0.06)] = -0.0
        return a

    for size in (1, 2, 3, 8, 64, 128):
        bank = WheelBank(config, robots, size)
        bank.state[:] = noise(bank.state.shape)
        bank.z[:, : bank.columns] = noise((bank.z.shape[0], bank.columns))
        direct = rng.random(size) < 0.25
        commands = rng.uniform(-1.0, 1.0, (size, 2, robots))
        for b in np.flatnonzero(direct):
            bank.set_direct(int(b), commands[b])
        lone = []
        for b in range(size):
            one = WheelBank(config, robots, 1)
            one.state[0] = bank.state[b]
            one.z[:, :robots] = bank.z[:, bank.columns_of(b)]
            if direct[b]:
                one.set_direct(0, commands[b])
            lone.append(one)
        for _ in range(2):
            for k in [bank, *lone]:
                k.pre_step()
                k.state[:, :, 3:5] *= -0.5  # "pymunk" changes the rows between the halves
                k.post_step()
        rows, slip, forces = bank.observe(None)
        picked = [size - 1, 0] if size > 1 else [0]
        rows_some, _, _ = bank.observe(picked)
        for b, one in enumerate(lone):
            cols = bank.columns_of(b)
            assert bank.state[b].tobytes() == one.state[0].tobytes(), (size, b)
            assert bank.z[:, cols].tobytes() == one.z[:, :robots].tobytes(), (size, b)
            r1, s1, f1 = one.observe(None)
            assert rows[b].tobytes() == r1[0].tobytes(), (size, b)
            assert slip[b].tobytes() == s1[0].tobytes(), (size, b)
            assert forces[b].tobytes() == f1[0].tobytes(), (size, b)
            r_one, _, _ = bank.observe([b])
            assert r_one[0].tobytes() == r1[0].tobytes()
        assert rows_some[0].tobytes() == rows[picked[0]].tobytes()
        assert math.isfinite(float(np.add.reduce(rows, axis=None)))


def test_the_batch_s_wheel_set_points_are_each_world_s_own() -> None:
    """``WorldBatch.set_wheel_target_lists`` sets every world's as its own would, motor
    commands overridden; a set-point that is not finite is refused naming its robot."""
    size = 4
    batch = WorldBatch(CONFIG, None, size)
    lone = [World(CONFIG) for _ in range(size)]
    n = len(batch.robot_ids)
    rng = np.random.default_rng(7)
    for tick in range(90):
        if tick % 30 == 0:  # some worlds on motor commands, which the set-points end
            u = rng.uniform(-1.0, 1.0, (n, 2))
            for w in (batch.worlds[1], lone[1]):
                w.set_motor_commands(u)
        lefts = [rng.uniform(-3.0, 3.0, n).tolist() for _ in range(size)]
        rights = [rng.uniform(-3.0, 3.0, n).tolist() for _ in range(size)]
        if tick % 3:
            batch.set_wheel_target_lists(lefts, rights)
            for w, left, right in zip(lone, lefts, rights, strict=True):
                w.set_wheel_target_lists(left, right)
        batch.step_tick()
        for b in range(size):
            lone[b].step_tick()
            assert _same(batch.worlds[b].snapshot(), lone[b].snapshot()), (tick, b)
    lefts = [[0.5] * n for _ in range(size)]
    lefts[2][1] = math.nan
    with pytest.raises(NonFiniteError, match=batch.robot_ids[1]):
        batch.set_wheel_target_lists(lefts, [[0.5] * n for _ in range(size)])
    with pytest.raises(ValueError, match="needs 4"):
        batch.set_wheel_target_lists(lefts[:3], lefts[:3])
