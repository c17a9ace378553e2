"""Output paths checked before a command does its work: every file or directory a command will
write (``--video``, ``--frames``, ``--trace``, ``--plot``, ``--save-baseline``, ``--out`` and the
files in it, ``--report`` and its ``videos/``, ``bench video --keep``) is checked before the
first tick by :func:`check_outputs`, so that a bad path is one line and exit status 2 at once,
not a traceback (or a lost file) after the whole match or batch was played.

A path that exists and is not a regular file (a FIFO, a device, a socket) is never written or
replaced; a directory where a file is wanted is refused; the directory that will hold a new
file must exist and be writable (outputs are written beside their target and renamed). No
output may be another output of the same run, nor one of its inputs (the scenario, a config, a
baseline): the same file by name, by a symbolic link or by a hard link.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from mirosot_sim.errors import InputError

SOURCE = "<command line>"


def _bad(key: str, path: str, message: str) -> InputError:
    return InputError(f"{path}: {message}", source=SOURCE, key=key)


def _kind(mode: int) -> str:
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def check_output_file(path: str, key: str) -> None:
    """``path`` can be written (created, or replaced when it is a regular file)."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise _bad(key, path, f"cannot be written ({exc.strerror})") from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise _bad(key, path, "is a directory, not a file")
        if not stat.S_ISREG(st.st_mode):
            raise _bad(key, path, f"is {_kind(st.st_mode)}; special files are never replaced")
        try:  # opened to append nothing: the file is not changed
            with p.open("ab"):
                pass
        except OSError as exc:
            raise _bad(key, path, f"exists and cannot be written ({exc.strerror})") from None
    _check_parent(p.parent, key, path)


def _check_parent(parent: Path, key: str, path: str) -> None:
    """``parent`` is a directory in which a file can be made (tried: a probe file is created
    and removed, which also tells a read-only file system or /proc, where access() would not)."""
    where = str(parent) or "."
    if not parent.is_dir():
        raise _bad(key, path, f"directory {where!r} does not exist")
    probe = parent / f".mirosot-sim-probe.{os.getpid()}"
    try:
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except OSError as exc:
        raise _bad(key, path, f"cannot write in {where!r} ({exc.strerror})") from None
    os.close(fd)
    probe.unlink(missing_ok=True)


def check_output_dir(path: str, key: str) -> None:
    """``path`` is a writable directory, or can be made (its nearest existing ancestor is a
    writable directory)."""
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise _bad(key, path, "exists and is not a directory")
        _check_parent(p, key, path)
        return
    ancestor = p.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise _bad(key, path, f"{str(ancestor)!r} is not a directory")
    _check_parent(ancestor, key, path)


@dataclass(frozen=True)
class Output:
    """A path a command will write: ``key`` is the option that named it (or that implies it,
    e.g. ``--out`` for ``OUT/results.jsonl``); ``directory`` for a folder of files."""

    key: str
    path: str
    directory: bool = False


def _identities(path: str) -> set[tuple[object, ...]]:
    """What makes two paths one file: the resolved name, and the inode when it exists."""
    ids: set[tuple[object, ...]] = {("name", os.path.realpath(path))}
    try:
        st = os.stat(path)
    except OSError:
        return ids
    ids.add(("inode", st.st_dev, st.st_ino))
    return ids


def _made_later(path: str, made: set[str]) -> bool:
    parent = os.path.dirname(os.path.realpath(path))
    return parent in made and not os.path.isdir(parent)


def check_outputs(outputs: Iterable[Output], inputs: Iterable[tuple[str, str]] = ()) -> None:
    """Every output of a run checked before it starts: each can be written
    (:func:`check_output_file`, :func:`check_output_dir`), no two are one file, and none is
    one of ``inputs`` (``(key, path)`` pairs: what the run reads). InputError naming the
    option and the path, else nothing."""
    listed = [o for o in outputs if o.path]
    made = {os.path.realpath(o.path) for o in listed if o.directory}
    for o in listed:
        if o.directory:
            check_output_dir(o.path, o.key)
        elif not os.path.exists(o.path) and _made_later(o.path, made):
            continue  # a file in a folder the run makes: the folder's check stands for it
        else:
            check_output_file(o.path, o.key)
    seen: list[tuple[set[tuple[object, ...]], Output]] = []
    for o in listed:
        ids = _identities(o.path)
        for other_ids, other in seen:
            if ids & other_ids:
                also = other.key if other.key != o.key else f"{other.key} ({other.path})"
                raise _bad(o.key, o.path, f"is also the run's {also} output: one file each")
        seen.append((ids, o))
    for key, path in inputs:
        if not path:
            continue
        ids = _identities(path)
        for other_ids, o in seen:
            if ids & other_ids:
                raise _bad(
                    o.key, o.path, f"is the run's {key} input {path}: an output never replaces it"
                )
