"""B physics worlds stepped together: one state buffer, one wheel model, B pymunk spaces (SI).

A :class:`WorldBatch` holds ``size`` worlds of the same config and robots. Each world has its own
pymunk Space, built exactly as a lone :class:`~mirosot_sim.physics.world.World` builds it (a
lone world *is* a batch of one), and they share:

- the *state buffer* ``state`` (size, bodies, 6): slot ``b`` holds world ``b``'s rows
  ``[angle, x, y, vx, vy, omega]`` (rad, m, m/s, rad/s; robots, ball, wheel probes, static
  body), and it is the very memory chipmunk reads before and writes after world ``b``'s step
  (:class:`~mirosot_sim.physics.bodyio.BodyIO`): nothing is copied;
- the wheel model ``wheels`` (:class:`~mirosot_sim.physics.robot.WheelBank`): the speed loops,
  the free speeds, the probes' rows and the wheels' speeds of all size x N robots in one set of
  numpy calls per substep.

One substep: the wheel model before the step (all worlds), each active space written, stepped
``dt`` and read back (a loop over the worlds), the wheel model after the step, then per world
the ball's friction mode and the goal latch (plain Python). A world's bits do not depend on the
batch it is in: every numpy call either acts elementwise or takes each world's product with the
same shapes as a batch of one would (``tests/physics/test_batch.py`` holds B worlds to B lone
ones, bit for bit).

Masks: ``active`` (a bool per slot, None: all) says which worlds advance; an inactive world's
space is not stepped, and its state rows and wheels are put back bit for bit after the batched
calls that went over them. :meth:`WorldBatch.renew` puts a new world (a fresh Space: no contact
cache carries over) in a slot, equal in every bit to a newly built lone world.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import numpy.typing as npt

from mirosot_sim.config.schema import Config
from mirosot_sim.physics.bodyio import STATE_COLUMNS, X, Y
from mirosot_sim.physics.robot import WHEEL_COLUMNS, WheelBank
from mirosot_sim.physics.snapshot import Snapshot, new_snapshot
from mirosot_sim.physics.world import World, check_robot_ids

FloatArray = npt.NDArray[np.float64]


class WorldBatch:
    """``size`` worlds of ``config`` with robots ``robot_ids`` (all of the config's when None),
    stepped together; ``worlds[b]`` is slot ``b``'s :class:`World`, with its whole API."""

    def __init__(
        self,
        config: Config,
        robot_ids: Sequence[str] | None,
        size: int,
        *,
        first: World | None = None,
    ) -> None:
        """``first``: the object slot 0's world is built into (how a lone World is made)."""
        if size < 1:
            raise ValueError(f"a batch has one world or more, not {size}")
        self.config = config
        self.size = size
        self.robot_ids = check_robot_ids(config, robot_ids)
        self.substeps = config.physics.substeps
        self.dt = config.physics.physics_dt_s
        n = self._count = len(self.robot_ids)
        self.state = np.zeros((size, 3 * n + 2, STATE_COLUMNS))
        self.wheels = WheelBank(config, n, size, self.state)
        self._pre_step = self.wheels.pre_step
        self._post_step = self.wheels.post_step
        self.worlds: list[World] = []
        for b in range(size):
            world = first if b == 0 and first is not None else World.__new__(World)
            world._build(self, b)
            self.worlds.append(world)
        #: What a substep loops over: each world's (slot, ball, ball row, field) and its step.
        self._pairs = [w._pair for w in self.worlds]
        self._moves = [w._move for w in self.worlds]
        #: (slot, hook) of :meth:`add_substep_hook`, told after each substep of their slot.
        self._substep_hooks: list[tuple[int, Callable[[], None]]] = []

    def renew(self, b: int) -> World:
        """A new world in slot ``b`` (a fresh Space; wheels at rest; start poses), equal in
        every bit to ``World(config, robot_ids)``; the slot's old world must not be used."""
        world = World.__new__(World)
        world._build(self, b)
        self.worlds[b] = world
        self._substep_hooks = [(s, h) for s, h in self._substep_hooks if s != b]
        self._pairs[b], self._moves[b] = world._pair, world._move
        return world

    def add_substep_hook(self, b: int, hook: Callable[[], None]) -> None:
        """Call ``hook()`` after every substep in which world ``b`` advances, with the world as
        that substep left it (its state, ``steps``, ``last_touch``, the ball's contacts): for
        instruments that watch inside a tick (``bench strikes``). Until slot ``b`` is renewed."""
        self._substep_hooks.append((b, hook))

    def _slots(self, active: Sequence[bool] | None) -> tuple[int, ...] | None:
        """The active slots, or None when all are."""
        if active is None:
            return None
        if len(active) != self.size:
            raise ValueError(f"active must have {self.size} entries, got {len(active)}")
        slots = tuple(b for b, on in enumerate(active) if on)
        return None if len(slots) == self.size else slots

    # --- commands --------------------------------------------------------------------------------
    def set_wheel_target_lists(self, lefts: list[list[float]], rights: list[list[float]]) -> None:
        """Every world's :meth:`World.set_wheel_target_lists` (``lefts[b]``, ``rights[b]``: world
        ``b``'s set-points in m/s, robot order) in one set of numpy calls, the same bits in each
        world. When a sum of them all is not finite, world after world, so the first world with
        a set-point that is not finite is refused as it alone would be."""
        if len(lefts) != self.size or len(rights) != self.size:
            raise ValueError(f"wheel set-points: a batch of {self.size} needs {self.size} lists")
        n = self._count
        flat: list[float] = []
        fits = True
        for side in (lefts, rights):
            for row in side:
                fits = fits and len(row) == n
                flat += row
        if not fits or not math.isfinite(sum(flat)):
            for world, left, right in zip(self.worlds, lefts, rights, strict=True):
                world.set_wheel_target_lists(left, right)
            return
        self.wheels.set_all_wheel_target_rows(np.array(flat, dtype=np.float64).reshape(2, -1))

    # --- stepping --------------------------------------------------------------------------------
    def step_tick(self, active: Sequence[bool] | None = None) -> list[int]:
        """One camera tick (``substeps`` steps) of each active world: the goal side (+1/-1) each
        entered first (latched at the first substep the ball is wholly inside, as
        :meth:`World.step_tick`), 0 if none or inactive."""
        return self._advance(self.substeps, self._slots(active))

    def _advance(self, steps: int, slots: Sequence[int] | None) -> list[int]:
        """``steps`` substeps of the worlds in ``slots`` (None: all); goals per slot."""
        if self._substep_hooks:
            return self._advance_watched(steps, slots)
        return self._advance_plain(steps, slots)

    def _advance_plain(self, steps: int, slots: Sequence[int] | None) -> list[int]:
        """:meth:`_advance` with no substep hook to tell."""
        size = self.size
        goals = [0] * size
        if slots is not None and not slots:
            return goals
        if slots is None:
            worlds, saved = self.worlds, None
        else:
            worlds = [self.worlds[b] for b in slots]
            chosen = set(slots)
            saved = self.wheels.saved([b for b in range(size) if b not in chosen])
        pairs = self._pairs if slots is None else [w._pair for w in worlds]
        moves = self._moves if slots is None else [w._move for w in worlds]
        pre_step, post_step = self._pre_step, self._post_step
        dt = self.dt
        hl = worlds[0]._half_length
        for _ in range(steps):
            pre_step()
            for move in moves:
                move(dt)
            post_step()
            for b, ball, row, field in pairs:
                if ball.touched or ball.contacts:
                    ball.in_contact()
                elif ball.countdown:
                    ball.countdown -= 1
                    if not ball.countdown:
                        ball.transition()
                if not goals[b] and abs(row[X]) > hl:
                    goals[b] = field.ball_in_goal(float(row[X]), float(row[Y]), ball.radius)
        if saved is not None:
            self.wheels.restore(saved)
        for world in worlds:
            world.steps += steps
        return goals

    def _advance_watched(self, steps: int, slots: Sequence[int] | None) -> list[int]:
        """:meth:`_advance` one substep at a time, the hooks told after each (the same
        calls in the same order: the same bits)."""
        goals = [0] * self.size
        chosen = range(self.size) if slots is None else slots
        for _ in range(steps):
            for b, side in enumerate(self._advance_plain(1, slots)):
                goals[b] = goals[b] or side
            for b, hook in list(self._substep_hooks):
                if b in chosen:
                    hook()
        return goals

    # --- observation -----------------------------------------------------------------------------
    def snapshots(self, active: Sequence[bool] | None = None) -> list[Snapshot | None]:
        """Each active world's :meth:`World.snapshot` (None for an inactive one), the rows of
        all of them observed in one set of numpy calls; the arrays are new and read-only."""
        return self._snapshots(self._slots(active))

    def _snapshots(self, slots: Sequence[int] | None) -> list[Snapshot | None]:
        out: list[Snapshot | None] = [None] * self.size
        if slots is not None and not slots:
            return out
        if slots is None and self.size == 1:
            slots = (0,)
        if slots is not None and len(slots) == 1:
            b = slots[0]
            rows, slip, forces = self.wheels.observe_one(b)
            rows.setflags(write=False)
            slip.setflags(write=False)
            forces.setflags(write=False)
            out[b] = self._snapshot(b, rows, slip, forces)
            return out
        rows_k, slip_k, forces_k = self.wheels.observe(slots)
        rows_k.setflags(write=False)
        slip_k.setflags(write=False)
        forces_k.setflags(write=False)
        for k, b in enumerate(range(self.size) if slots is None else slots):
            out[b] = self._snapshot(b, rows_k[k], slip_k[k], forces_k[k])
        return out

    def _snapshot(self, b: int, rows: FloatArray, slip: FloatArray, forces: FloatArray) -> Snapshot:
        """Slot ``b``'s snapshot from its observed rows (N + 1, 13), slip and forces (read-only
        arrays; views of them are the snapshot's arrays)."""
        n, world = self._count, self.worlds[b]
        return new_snapshot(  # positional, in field order: Snapshot(...) without its __init__
            world.steps / world._rate,  # t_s
            self.robot_ids,
            rows[0:n, 0:3],  # robot_pose
            rows[0:n, 3:6],  # robot_velocity
            rows[0:n, WHEEL_COLUMNS],  # wheel_speed
            slip,  # wheel_slip
            forces,  # wheel_force_xy
            rows[n, 0:2],  # ball_position
            rows[n, 3:5],  # ball_velocity
            world.last_touch,
            world.robot_collisions,
        )
