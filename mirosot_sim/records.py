"""A cheaper constructor for the frozen, slotted dataclasses built at every tick: the records
(snapshots, camera detections, estimates) and the commands the match loop mirrors for the away
team. Pure Python: every layer may import it."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, TypeVar

RecordT = TypeVar("RecordT")


def record_maker(cls: type[RecordT]) -> Callable[..., RecordT]:
    """A cheaper ``cls(*values)`` for a frozen, slotted dataclass ``cls`` (all fields given).

    A frozen dataclass's ``__init__`` sets each field with its own ``object.__setattr__`` call
    (about 60 ns a field: 0.6 microseconds for a snapshot). The maker is a mutable twin class
    with the same fields and slots, whose ``__init__`` stores them plainly and then turns the
    new instance into a ``cls`` by assigning its ``__class__`` (Python allows it between classes
    of the same slots): about a quarter of the cost, and the instance that ``cls(*values)``
    makes. It does not run ``cls.__post_init__``: callers pass values that need no checking.
    ``cls`` itself is returned when it is not such a class or the twin does not turn into one.
    """
    params = getattr(cls, "__dataclass_params__", None)
    names = tuple(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]
    if params is None or not params.frozen or getattr(cls, "__slots__", None) != names:
        return cls

    def become(record: Any) -> None:
        record.__class__ = cls

    twin: Callable[..., RecordT] = dataclasses.make_dataclass(
        f"_Mutable{cls.__name__}",
        names,
        slots=True,
        eq=False,
        repr=False,
        namespace={"__post_init__": become},
    )
    probe = tuple(object() for _ in names)
    try:
        made = twin(*probe)
    except TypeError:  # pragma: no cover - the slots' layout differs after all
        return cls
    if type(made) is not cls or tuple(getattr(made, n) for n in names) != probe:
        return cls  # pragma: no cover
    return twin
