"""The stepping API's arguments checked where they enter (``Match(seed=, duration_s=)``,
``Match.reset(seed)``, ``Match.step(commands)``): a bad one is refused before anything changes,
with an error naming the argument (ValueError for a bad value, TypeError for a wrong kind), so a
refused call leaves the match as it was. Seeds are whole numbers >= 0 (any integer type, numpy's
too); a duration is a finite number of simulated seconds > 0.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping

from mirosot_sim.errors import quote


def _is_bool(value: object) -> bool:
    return isinstance(value, bool) or type(value).__name__ == "bool_"  # numpy's bool too


def check_seed(seed: object, name: str = "seed") -> int:
    """``seed`` as an int: a whole number >= 0 (numpy's SeedSequence takes no negative one)."""
    if not isinstance(seed, numbers.Integral) or _is_bool(seed):
        raise TypeError(
            f"{name} must be a whole number >= 0, got {type(seed).__name__} {quote(seed)}"
        )
    if int(seed) < 0:
        raise ValueError(f"{name} must be a whole number >= 0, got {quote(seed)}")
    return int(seed)


def check_duration(duration_s: object, name: str = "duration_s") -> float:
    """``duration_s`` as a float: finite simulated seconds > 0."""
    if not isinstance(duration_s, numbers.Real) or _is_bool(duration_s):
        raise TypeError(
            f"{name} must be a number of seconds > 0, got {type(duration_s).__name__} "
            f"{quote(duration_s)}"
        )
    value = float(duration_s)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number of seconds > 0, got {quote(duration_s)}")
    return value


def check_commands(commands: object) -> None:
    """``step``'s ``commands``: None or a mapping of robot ids to commands (TypeError)."""
    if commands is not None and not isinstance(commands, Mapping):
        raise TypeError(
            "commands must be a mapping of robot ids to commands (or None), got "
            f"{type(commands).__name__} {quote(commands)}"
        )
