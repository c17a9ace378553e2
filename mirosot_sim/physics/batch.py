"""Stand-in for the physics batch (``WorldBatch``, docs/design.md "Many matches in one
process"): the names and signatures the match batch codes against, each call a loop over the
single worlds. The physics owner's batched implementation replaces this file.

Each slot holds one :class:`~mirosot_sim.physics.world.World`; ``active`` (one bool a slot,
``None``: all) leaves an inactive slot's world untouched.
"""

from __future__ import annotations

from collections.abc import Sequence

from mirosot_sim.config.schema import Config
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.physics.world import World


class WorldBatch:
    """Stand-in: ``size`` worlds of ``robot_ids`` (``None``: all), stepped one after the other."""

    def __init__(self, config: Config, robot_ids: Sequence[str] | None, size: int) -> None:
        self.config = config
        self.robot_ids = robot_ids
        self.size = size
        self.worlds: list[World] = []  # filled by renew, slot by slot

    def renew(self, b: int) -> World:
        """A fresh world in slot ``b`` (the same as ``World(config, robot_ids)`` new)."""
        world = World(self.config, self.robot_ids)
        if b < len(self.worlds):
            self.worlds[b] = world
        else:
            self.worlds.append(world)
        return world

    def step_tick(self, active: Sequence[bool] | None = None) -> list[int]:
        """One camera tick of each active world: its goal side as ``World.step_tick``; 0 if
        inactive."""
        if active is None:
            return [w.step_tick() for w in self.worlds]
        return [w.step_tick() if on else 0 for w, on in zip(self.worlds, active, strict=True)]

    def snapshots(self, active: Sequence[bool] | None = None) -> list[Snapshot | None]:
        """Each active world's ``World.snapshot()``; ``None`` if inactive."""
        if active is None:
            return [w.snapshot() for w in self.worlds]
        return [w.snapshot() if on else None for w, on in zip(self.worlds, active, strict=True)]
