"""Stop signals and a closed stdout, for every sub-command.

While a command runs, SIGINT, SIGTERM and SIGHUP raise :class:`~mirosot_sim.errors.Interrupted`
in the main thread (once: further stop signals are ignored while the command cleans up, which
takes a few seconds at most), so that the same clean-up runs for each (a recording is
finalised, a batch stops its workers and writes what it finished) and the command exits with
128 + the signal's number: 130, 143, 129. A signal that the caller ignores (``nohup``, a
background job of a shell without job control) stays ignored. The handlers of the caller are
put back afterwards (tests call ``main`` in-process). The signal is also remembered
(:func:`received`), so that the exit status is right where a library turned the exception into
a plain KeyboardInterrupt (Ray's ``wait`` does) or where a command caught it to print what it
has (``serve``). A reader that closes the pipe
(``plan --json | head``) ends the command quietly, exit status 141 (128 + SIGPIPE).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

from mirosot_sim.errors import SIGNAL_EXIT_BASE, Interrupted, interrupt

#: The signals that stop a command.
STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
#: Exit status when stdout was closed by its reader (128 + SIGPIPE, as a shell reports it).
EXIT_CLOSED_STDOUT = SIGNAL_EXIT_BASE + getattr(signal, "SIGPIPE", 13)


class _Received:
    """The stop signal the running command got, if any (set by the handler, cleared when a
    command starts)."""

    signal: Interrupted | None = None


def received(exc: KeyboardInterrupt | None = None) -> Interrupted:
    """The stop signal behind ``exc`` (or behind the command's stop): ``exc`` itself when it is
    an :class:`Interrupted`, else the signal the handler saw, else SIGINT (a Ctrl-C that came
    as a KeyboardInterrupt)."""
    if isinstance(exc, Interrupted):
        return exc
    return _Received.signal or Interrupted(signal.SIGINT, "SIGINT")


def _raise_interrupted(signum: int, frame: FrameType | None) -> None:
    for other in STOP_SIGNALS:  # the clean-up that follows is not cut short by a second one
        signal.signal(other, signal.SIG_IGN)
    name = signal.Signals(signum).name
    _Received.signal = Interrupted(signum, name)
    interrupt(signum, name)  # raises, now or where it is safe


@contextmanager
def stop_signals() -> Iterator[None]:
    """Turn SIGINT, SIGTERM and SIGHUP into ``Interrupted`` inside the block (main thread
    only: elsewhere signals cannot be handled and the block runs unchanged)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _Received.signal = None
    previous: dict[int, Any] = {}
    for signum in STOP_SIGNALS:
        if signal.getsignal(signum) is signal.SIG_IGN:
            continue  # ignored by whoever started us (nohup, a background job): left so
        previous[signum] = signal.signal(signum, _raise_interrupted)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler if handler is not None else signal.SIG_DFL)


def silence_stdout() -> None:
    """After a BrokenPipeError: point stdout at /dev/null, so that the interpreter's last flush
    at exit does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass
