"""Files replaced atomically: the text goes to a temporary file beside the target, is flushed to
disk, then renamed over the target, so a stop in the middle leaves the old file and no
temporary one (summary.json, baselines, results.jsonl, the HTML report). A target that is not a
regular file (a directory, a FIFO, a device) is never replaced: OSError, the target unchanged."""

from __future__ import annotations

import errno
import os
import stat
from collections.abc import Iterable
from pathlib import Path


def write_text_atomic(path: str | Path, chunks: str | Iterable[str]) -> Path:
    """Replace ``path`` with ``chunks`` (one string, or strings written in turn); returns it."""
    target = Path(path)
    try:
        mode = target.stat().st_mode
    except FileNotFoundError:
        mode = None
    if mode is not None and not stat.S_ISREG(mode):
        raise OSError(errno.EEXIST, "not a regular file: it is never replaced", str(target))
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        with tmp.open("w", encoding="utf-8") as f:
            f.writelines([chunks] if isinstance(chunks, str) else chunks)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)
    return target
