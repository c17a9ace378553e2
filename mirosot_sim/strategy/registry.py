"""Built-in teams by name, and users' own strategies by ``package.module:Class``.

Own teams import without set-up: the scenario's directory and the current directory are added
to the end of ``sys.path`` before a ``package.module:Class`` is imported (in ``run``, in batch
workers and in Ray tasks alike). A strategy may declare its parameters as a frozen dataclass,
the class attribute ``Params``: the config loader builds it from the scenario's ``params``
(unknown keys with "did you mean", types and ranges, ``file:line: key: message``) and the
strategy is given that instance instead of the plain mapping.
"""

from __future__ import annotations

import importlib
import inspect
import os
import sys
from collections.abc import Iterable, Mapping
from dataclasses import is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mirosot_sim.config import Item, build
from mirosot_sim.errors import InputError
from mirosot_sim.strategy.faults import StrategyError

#: Built-in strategies: name -> "module:Class", imported when a match needs them.
STRATEGIES: dict[str, str] = {
    "default": "mirosot_sim.strategy.default:DefaultStrategy",
    "idle": "mirosot_sim.strategy.simple:IdleStrategy",
    "scripted": "mirosot_sim.strategy.simple:ScriptedStrategy",
    "strikers": "mirosot_sim.strategy.naive:StrikersStrategy",
    "keeper_and_strikers": "mirosot_sim.strategy.naive:KeeperAndStrikersStrategy",
}


def add_import_dirs(dirs: Iterable[str | Path] = ()) -> None:
    """Put ``dirs`` and the current directory at the end of ``sys.path`` (once each)."""
    for d in (*dirs, os.getcwd()):
        path = str(Path(d).resolve())
        if path not in sys.path:
            sys.path.append(path)


def resolve(name: str, import_dirs: Iterable[str | Path] = ()) -> Any:
    """The class behind a strategy name or ``package.module:Class`` reference (own modules are
    found in ``import_dirs`` and the current directory too)."""
    target = STRATEGIES.get(name, name)
    module_name, _, class_name = target.partition(":")
    if not module_name or not class_name:
        raise InputError(f"unknown strategy {name!r} (built-ins: {', '.join(STRATEGIES)})")
    if name not in STRATEGIES:
        add_import_dirs(import_dirs)
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise InputError(f"cannot import strategy module {module_name!r}: {exc}") from None
    except Exception as exc:  # the module itself raised while it was imported
        raise StrategyError("", name, exc, kind="import") from exc
    try:
        cls = getattr(module, class_name)
    except AttributeError:
        raise InputError(f"module {module_name!r} has no class {class_name!r}") from None
    return cls


def check_class(name: str, cls: Any) -> None:
    """Raise InputError unless ``cls`` can be a strategy: a class (or factory) taking
    ``(team, params, rng)`` whose instances have a ``decide`` method."""
    if not callable(cls):
        raise InputError(f"strategy {name!r} is a {type(cls).__name__}, not a class")
    if inspect.isclass(cls) and not callable(getattr(cls, "decide", None)):
        raise InputError(f"strategy {name!r} has no decide(view) method")
    try:
        signature = inspect.signature(cls)
    except (TypeError, ValueError):  # a builtin without a signature: tried when built
        return
    try:
        signature.bind("home", {}, None)
    except TypeError as exc:
        raise InputError(
            f"strategy {name!r} cannot be built as {getattr(cls, '__name__', name)}"
            f"(team, params, rng): {exc}"
        ) from None


def _as_item(value: Any, source: str) -> Item:
    """A plain value as an Item tree (for params given in code, without a file)."""
    if isinstance(value, Mapping):
        return Item({str(k): _as_item(v, source) for k, v in value.items()}, source, None)
    if isinstance(value, list | tuple):
        return Item([_as_item(v, source) for v in value], source, None)
    return Item(value, source, None)


def strategy_params(
    cls: Any, params: Mapping[str, Any], item: Item | None = None, key: str = "params"
) -> Any:
    """What ``cls`` is built with: its ``Params`` dataclass built strictly from ``item`` (or
    from ``params`` when there is no file), or the plain mapping when it declares none."""
    declared = getattr(cls, "Params", None)
    if declared is None or not (isinstance(declared, type) and is_dataclass(declared)):
        return dict(params)
    if item is None:
        item = _as_item(dict(params), "<params>")
    return build(declared, item, key)


def make_strategy(
    name: str,
    team: str,
    params: Mapping[str, Any],
    rng: np.random.Generator,
    *,
    import_dirs: Iterable[str | Path] = (),
    params_item: Item | None = None,
    params_key: str = "params",
) -> Any:
    """Build a team's strategy: ``cls(team, params, rng)``; it must have ``decide(view)``.

    Bad input (no such module or class, a constructor that does not take the three arguments,
    bad parameters) is an InputError; a constructor that raises is a :class:`StrategyError`
    of kind ``constructor``.
    """
    try:
        cls = resolve(name, import_dirs)
    except StrategyError as exc:  # the module raised when imported: name the team
        raise StrategyError(team, name, exc.error, kind="import") from exc.error
    check_class(name, cls)
    built_params = strategy_params(cls, params, params_item, params_key)
    try:
        strategy = cls(team, built_params, rng)
    except Exception as exc:  # the author's constructor raised
        raise StrategyError(team, name, exc, kind="constructor") from exc
    if not callable(getattr(strategy, "decide", None)):
        raise InputError(f"strategy {name!r} has no decide(view) method")
    return strategy
