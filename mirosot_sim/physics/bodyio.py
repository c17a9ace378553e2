"""One numpy array of every body's state, read from and written to pymunk in one call each.

The *state buffer* is pymunk.batch's float array seen as a (bodies, 6) numpy array of rows
``[angle, x, y, vx, vy, omega]`` (SI units) in pymunk's body iteration order. :meth:`read`
refreshes it from the space after a step, :meth:`write` pushes it into the space before one.

``pymunk.batch.get_space_bodies`` / ``set_space_bodies`` do this, but each call spends more time
in Python (allocating the C call's argument struct, looking up the C iterator functions) than in
C: about 2.5 of the 4 microseconds a physics step spends on them. With ``fast=True`` (the
default) this class builds that argument struct once and calls the same C function
(``cpSpaceEachBody`` with pymunk's batch iterators) directly. It reaches into pymunk's private
names to do so (``pymunk._chipmunk``, ``Space._space``, ``Buffer._float_arr``), so it checks at
construction that the fast calls produce exactly what the public ones do, and falls back to the
public functions if anything is missing or different (pymunk is pinned to 7.x).

:func:`space_stepper` does the same for ``Space.step``: see there.
"""

from __future__ import annotations

from collections.abc import Callable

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


class BodyIO:
    """The state buffer of a space whose set of bodies no longer changes.

    ``read()`` refreshes the buffer from the space (after a step), ``write()`` pushes it into the
    bodies (before a step); ``fast`` tells which implementation they are.
    """

    def __init__(self, space: pymunk.Space, fast: bool = True) -> None:
        check_layout()
        self.space = space
        self.buffer = pb.Buffer()
        pb.get_space_bodies(space, FIELDS, self.buffer)
        # The array is filled once to its final size, so pymunk never reallocates it: the view
        # stays valid as long as no body is added or removed.
        self.state: FloatArray = np.frombuffer(self.buffer.float_buf(), dtype=np.float64).reshape(
            -1, STATE_COLUMNS
        )
        self.read: Callable[[], None] = self.public_read
        self.write: Callable[[], None] = self.public_write
        self.fast = False
        if fast:
            self._setup_fast()

    def public_read(self) -> None:
        self.buffer.clear()
        pb.get_space_bodies(self.space, FIELDS, self.buffer)

    def public_write(self) -> None:
        pb.set_space_bodies(self.space, FIELDS, self.buffer)

    def _setup_fast(self) -> None:
        try:
            from pymunk._chipmunk import ffi, lib

            data = ffi.new("pmBatchedData *")
            data.fields = FIELDS.value
            array = self.buffer._float_arr
            data.floatArray = array
            data.intArray = self.buffer._int_arr
            get_fn = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
            set_fn = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
            each = lib.cpSpaceEachBody
            space = self.space._space
        except (ImportError, AttributeError, TypeError):  # pragma: no cover - another pymunk
            return

        def fast_read() -> None:
            array.num = 0
            each(space, get_fn, data)

        def fast_write() -> None:
            count = array.num
            array.num = 0  # the setter reads from the start and counts up again
            each(space, set_fn, data)
            array.num = count

        before = self.state.copy()
        fast_read()
        same = np.array_equal(before, self.state)
        fast_write()
        self.public_read()
        if same and np.array_equal(before, self.state):
            self.read, self.write, self.fast = fast_read, fast_write, True
        else:  # pragma: no cover - pymunk changed underneath
            self.state[:] = before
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
    built before its first step whose callbacks add and remove nothing. It reaches into pymunk's
    private names (``Space._space``, ``_locked`` and the bookkeeping containers), so it checks
    them and that a zero step leaves every body as it was, and else returns ``space.step``.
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

    def fast_step(dt: float) -> None:
        if to_check:  # bodies added since the last step: pymunk checks them
            space.step(0.0)
        space._locked = True
        cp_step(cp_space, dt)
        space._locked = False
        if deferred[0] or deferred[1] or deferred[2]:  # callbacks asked for adds or removes
            space.step(0.0)

    return fast_step
