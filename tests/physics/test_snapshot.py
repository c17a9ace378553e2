"""record_maker: the cheaper constructor of the per-tick records makes what their __init__ makes."""

from __future__ import annotations

import dataclasses

import pytest

from mirosot_sim.config import default_config
from mirosot_sim.physics.snapshot import Snapshot, new_snapshot
from mirosot_sim.physics.world import World
from mirosot_sim.records import record_maker
from mirosot_sim.vision import Detections, Estimate


@dataclasses.dataclass(frozen=True)
class _NoSlots:
    a: float


@dataclasses.dataclass(slots=True)
class _NotFrozen:
    a: float


def test_record_maker_makes_the_same_frozen_instance() -> None:
    for cls in (Snapshot, Detections, Estimate):
        make = record_maker(cls)
        assert make is not cls
        values = [object() for _ in dataclasses.fields(cls)]
        made = make(*values)
        assert type(made) is cls
        fields = dataclasses.fields(cls)
        assert all(getattr(made, f.name) is v for f, v in zip(fields, values, strict=True))
        with pytest.raises(dataclasses.FrozenInstanceError):
            made.t_s = 1.0  # type: ignore[misc]


def test_record_maker_leaves_other_classes_alone() -> None:
    assert record_maker(_NoSlots) is _NoSlots
    assert record_maker(_NotFrozen) is _NotFrozen


def test_world_snapshot_equals_the_dataclass_constructor() -> None:
    world = World(default_config())
    for _ in range(3):
        world.step_tick()
    snap = world.snapshot()
    assert new_snapshot is not Snapshot and type(snap) is Snapshot
    values = {f.name: getattr(snap, f.name) for f in dataclasses.fields(Snapshot)}
    again = Snapshot(**values)
    assert repr(again) == repr(snap)
    assert dataclasses.replace(snap, t_s=2.0).t_s == 2.0
    assert not snap.robot_pose.flags.writeable and not snap.wheel_force_xy.flags.writeable
