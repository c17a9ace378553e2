"""One numpy array of every body's state, read from and written to pymunk in one call each.

The *state rows* of a space are a (bodies, 6) numpy array of rows ``[angle, x, y, vx, vy,
omega]`` (SI units: rad, m, m/s, rad/s) in pymunk's body iteration order, usually one slot of a
batch's (worlds, bodies, 6) buffer. :meth:`BodyIO.read` refreshes them from the space after a
step, :meth:`BodyIO.write` pushes them into the space before one.

``pymunk.batch.get_space_bodies`` / ``set_space_bodies`` do this, but each call spends more time
in Python (allocating the C call's argument struct, looking up the C iterator functions) than in
C: about 2.5 of the 4 microseconds a physics step spends on them. With ``fast=True`` (the
default) this class builds that argument struct once, with a float array whose memory is the
state rows themselves, and calls the same C function (``cpSpaceEachBody`` with pymunk's batch
iterators) directly: nothing is copied. It reaches into pymunk's private
names to do so (``pymunk._chipmunk``, ``Space._space``, ``Buffer._float_arr``), so it checks at
construction that the fast calls produce exactly what the public ones do, and falls back to the
public functions if anything is missing or different (pymunk is pinned to 7.x).

:func:`space_stepper` does the same for ``Space.step``: see there; :func:`space_advancer`
puts write, step and read together in one call.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import pymunk
import pymunk.batch as pb

FloatArray = npt.NDArray[np.float64]

#: Columns of a state row: the layout pymunk.batch gives for these fields.
ANGLE, X, Y, VX, VY, OMEGA = range(6)
STATE_COLUMNS = 6
FIELDS = (
    pb.BodyFields.ANGLE | pb.BodyFields.POSITION | pb.BodyFields.VELOCITY
) | pb.BodyFields.ANGULAR_VELOCITY


def check_layout() -> None:
    """Raise if pymunk.batch packs the fields differently from the column constants."""
    layout = pb.get_body_layout(FIELDS)
    expected = {
        pb.BodyFields.ANGLE: (ANGLE, 1),
        pb.BodyFields.POSITION: (X, 2),
        pb.BodyFields.VELOCITY: (VX, 2),
        pb.BodyFields.ANGULAR_VELOCITY: (OMEGA, 1),
    }
    for flag, where in expected.items():
        if layout[flag] != where or layout.float_stride != STATE_COLUMNS:
            raise RuntimeError(f"pymunk.batch packs {flag} at {layout[flag]}, expected {where}")


@dataclass(frozen=True)
class _FastCalls:
    """The C functions and argument structs of :class:`BodyIO`'s fast read and write."""

    each: Any  # cpSpaceEachBody
    space: Any  # the cpSpace
    get_fn: Any  # pymunk's batch getter and setter iterators
    set_fn: Any
    data: Any  # the pmBatchedData, whose float array is ``array``
    array: Any
    state: FloatArray  # the memory ``array`` points into


class BodyIO:
    """The state rows of a space whose set of bodies no longer changes.

    ``state`` is the memory the rows live in: a C-contiguous (bodies, 6) array, world ``b``'s
    slot of a batch's buffer (a new array when not given); it is filled from the space here.
    ``read()`` refreshes it from the space (after a step), ``write()`` pushes it into the bodies
    (before a step); ``fast`` tells which implementation they are. The fast calls hand
    chipmunk a float array of pymunk's batch API whose memory *is* ``state`` (no copy); the
    public ones go through a :class:`pymunk.batch.Buffer` and copy.
    """

    def __init__(
        self, space: pymunk.Space, state: FloatArray | None = None, fast: bool = True
    ) -> None:
        check_layout()
        self.space = space
        self.buffer = pb.Buffer()
        pb.get_space_bodies(space, FIELDS, self.buffer)
        rows = self._buffer_rows()
        self.bodies = len(rows)
        if state is None:
            state = np.empty_like(rows)
        if state.shape != rows.shape or not state.flags.c_contiguous:
            raise ValueError(f"the state rows must be a C-contiguous {rows.shape} array")
        state[:] = rows
        self.state: FloatArray = state
        self.read: Callable[[], None] = self.public_read
        self.write: Callable[[], None] = self.public_write
        self.fast = False
        self.fast_calls: _FastCalls | None = None
        if fast:
            self._setup_fast()

    def _buffer_rows(self) -> FloatArray:
        return np.frombuffer(self.buffer.float_buf(), dtype=np.float64).reshape(-1, STATE_COLUMNS)

    def check_bodies(self) -> None:
        """Raise if bodies were added to the space or removed since the rows were laid out."""
        count = len(self.space.bodies) + 1  # and the static body
        if count != self.bodies:
            raise RuntimeError(
                f"a world's bodies are fixed once it is built: its space has {count}, "
                f"its state rows {self.bodies}"
            )

    def public_read(self) -> None:
        self.buffer.clear()
        pb.get_space_bodies(self.space, FIELDS, self.buffer)
        self.state[:] = self._buffer_rows()

    def public_write(self) -> None:
        self._buffer_rows()[:] = self.state
        pb.set_space_bodies(self.space, FIELDS, self.buffer)

    def _setup_fast(self) -> None:
        try:
            from pymunk._chipmunk import ffi, lib

            array = ffi.new("pmFloatArray *")
            array.arr = ffi.cast("double *", self.state.ctypes.data)
            # chipmunk grows the array when a push comes within two of ``max``: far beyond the
            # rows, it never does (check_bodies keeps the pushes within them).
            array.max = 1 << 30
            array.num = self.state.size
            data = ffi.new("pmBatchedData *")
            data.fields = FIELDS.value
            data.floatArray = array
            data.intArray = self.buffer._int_arr
            get_fn = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
            set_fn = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
            each = lib.cpSpaceEachBody
            space = self.space._space
        except (ImportError, AttributeError, TypeError):  # pragma: no cover - another pymunk
            return
        state = self.state

        def fast_read() -> None:
            array.num = 0
            each(space, get_fn, data)

        def fast_write() -> None:
            array.num = 0  # the setter reads from the start and counts up
            each(space, set_fn, data)

        before = state.copy()
        fast_read()
        same = array.num == state.size and np.array_equal(before, state)
        fast_write()
        self.public_read()
        if same and np.array_equal(before, state):
            self.read, self.write, self.fast = fast_read, fast_write, True
            #: What a fused step needs (:func:`space_advancer`): the C calls and their data
            #: (which point at ``state``).
            self.fast_calls = _FastCalls(each, space, get_fn, set_fn, data, array, state)
        else:  # pragma: no cover - pymunk changed underneath
            state[:] = before
            self.public_write()


def space_stepper(io: BodyIO) -> Callable[[float], None]:
    """A function stepping ``io.space`` by ``dt`` (s) as ``Space.step`` does, with less Python.

    ``Space.step`` wraps chipmunk's ``cpSpaceStep`` in bookkeeping that costs about 0.4
    microseconds a step (more than the C step of an empty space): it checks the masses of bodies
    added since the last step, locks the space so that callbacks' adds and removes are deferred,
    and afterwards runs what was deferred and the post-step callbacks. The returned function
    calls ``cpSpaceStep`` directly under the same lock, and hands over to ``space.step(0.0)``
    (chipmunk does not step for a zero ``dt``; pymunk still does its bookkeeping) only when
    there is something to check before the step or deferred work after it: never, in a world
    built before its first step whose callbacks add and remove nothing; after deferred work it
    checks that the bodies are still those of the state rows (:meth:`BodyIO.check_bodies`). It
    reaches into pymunk's private names (``Space._space``, ``_locked`` and the bookkeeping
    containers), so it checks them and that a zero step leaves every body as it was, and else
    returns ``space.step``.
    """
    space = io.space
    try:
        from pymunk._chipmunk import lib

        cp_step = lib.cpSpaceStep
        cp_space = space._space
        to_check = space._bodies_to_check
        deferred = (space._add_later, space._remove_later, space._post_step_callbacks)
        known = not space.threaded and isinstance(space._locked, bool)
    except (ImportError, AttributeError):  # pragma: no cover - another pymunk
        return space.step
    before = io.state.copy()
    space.step(0.0)  # checks the bodies added so far; must not move anything
    io.read()
    if not known or to_check or not np.array_equal(before, io.state):  # pragma: no cover
        return space.step
    check = io.check_bodies

    def fast_step(dt: float) -> None:
        if to_check:  # bodies added since the last step: pymunk checks them
            space.step(0.0)
        space._locked = True
        cp_step(cp_space, dt)
        space._locked = False
        if deferred[0] or deferred[1] or deferred[2]:  # callbacks asked for adds or removes
            space.step(0.0)
            check()

    fast_step.parts = (cp_step, cp_space, to_check, deferred)  # type: ignore[attr-defined]
    return fast_step


def space_advancer(io: BodyIO, step: Callable[[float], None]) -> Callable[[float], None]:
    """One physics step of ``io.space`` between its state rows: write them into the bodies,
    ``step(dt)``, read them back, in one call.

    The rows must stay those of the space's bodies (the fast read writes them in place):
    :meth:`BodyIO.check_bodies` runs before the write whenever pymunk has new bodies to look
    at, and after deferred adds and removes. With the fast read and write and
    :func:`space_stepper`'s step the three are fused into one function calling chipmunk
    directly (the same C calls in the same order); with anything else the check runs before
    the write and after the step, every time.
    """
    write, read, check = io.write, io.read, io.check_bodies
    parts = getattr(step, "parts", None)
    calls = io.fast_calls
    if parts is None or calls is None:

        def checked(dt: float) -> None:
            check()
            write()
            step(dt)
            check()
            read()

        return checked

    cp_step, cp_space, to_check, deferred = parts
    each, space, get_fn, set_fn, data, array = (
        calls.each,
        calls.space,
        calls.get_fn,
        calls.set_fn,
        calls.data,
        calls.array,
    )
    pm_space = io.space

    def advance(dt: float) -> None:
        if to_check:  # bodies added since the last step: refused, else pymunk checks them
            check()
            pm_space.step(0.0)
        array.num = 0  # the setter reads from the start and counts up
        each(space, set_fn, data)
        pm_space._locked = True
        cp_step(cp_space, dt)
        pm_space._locked = False
        if deferred[0] or deferred[1] or deferred[2]:  # callbacks asked for adds or removes
            pm_space.step(0.0)
            check()
        array.num = 0
        each(space, get_fn, data)

    return advance
