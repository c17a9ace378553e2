"""Strict loader: YAML Item trees -> frozen, typed :mod:`~mirosot_sim.config.schema` dataclasses.

Rejects unknown keys (suggesting the closest valid name), wrong types, out-of-range values and
clocks that are not whole multiples of each other. Every error is one line naming the file, the
dotted key path and the line. ``build`` is the project's one strict reader: scenario files
(teams, placement, script commands, expectations) are read by it too. ``*_rad`` fields are read
from ``*_deg`` keys (degrees at the edge).
"""

from __future__ import annotations

import difflib
import math
import types
import typing
from dataclasses import MISSING, fields, is_dataclass
from pathlib import Path
from typing import Any, TypeVar

from mirosot_sim.config.schema import LEAGUES, Config
from mirosot_sim.config.yamlsource import Item, load_yaml, merge
from mirosot_sim.errors import InputError

DEFAULT_CONFIG_PATH = Path(__file__).resolve().parent.parent / "data" / "default.yaml"
LEAGUES_DIR = DEFAULT_CONFIG_PATH.parent / "leagues"

T = TypeVar("T")

_TYPE_NAMES = {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}


def yaml_key(field_name: str) -> str:
    """The YAML key of a dataclass field: angles are degrees at the edge."""
    return field_name[: -len("_rad")] + "_deg" if field_name.endswith("_rad") else field_name


def field_name(key: str) -> str:
    """The dataclass field of a YAML key (``yaml_key`` the other way round)."""
    return key[: -len("_deg")] + "_rad" if key.endswith("_deg") else key


def fail(message: str, item: Item, key: str) -> InputError:
    """The error ``message`` about ``item`` at the dotted ``key`` (file and line from the item)."""
    return InputError(message, source=item.source, key=key, line=item.line)


def _convert_scalar(tp: type, item: Item, key: str) -> Any:
    value = item.value
    if tp is bool:
        if isinstance(value, bool):
            return value
    elif tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and value.is_integer():
            return int(value)
    elif tp is float:
        if isinstance(value, int | float) and not isinstance(value, bool):
            if not math.isfinite(value):
                raise fail(f"must be a finite number, got {value!r}", item, key)
            return float(value)
    elif tp is str:
        if isinstance(value, str):
            return value
    else:  # pragma: no cover - a schema bug, not user input
        raise TypeError(f"unsupported config type {tp!r} at {key}")
    raise fail(f"expected {_TYPE_NAMES[tp]}, got {_got(value)}", item, key)


def _got(value: Any) -> str:
    """What a YAML value is, for an error message."""
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    return f"{type(value).__name__} {value!r}"


def _check_range(value: Any, meta: typing.Mapping[str, Any], item: Item, key: str) -> None:
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise fail(f"must be one of {', '.join(map(str, choices))}; got {value!r}", item, key)
    lo, hi = meta.get("lo"), meta.get("hi")
    if isinstance(value, bool) or not isinstance(value, int | float):
        return
    shown = math.degrees(value) if key.endswith("_deg") else value
    lo_shown = math.degrees(lo) if (lo is not None and key.endswith("_deg")) else lo
    hi_shown = math.degrees(hi) if (hi is not None and key.endswith("_deg")) else hi
    if lo is not None and (value <= lo if meta.get("lo_open") else value < lo):
        sign = ">" if meta.get("lo_open") else ">="
        raise fail(f"must be {sign} {lo_shown:g}, got {shown:g}", item, key)
    if hi is not None and value > hi:
        raise fail(f"must be <= {hi_shown:g}, got {shown:g}", item, key)


def unknown(
    name: str, item: Item, key: str, valid: typing.Iterable[str], what: str = "key"
) -> InputError:
    """The error for an unknown ``what`` (a key, a command, ...) at ``key``, suggesting the
    closest valid name (or listing them all when none is close)."""
    valid = list(valid)
    close = difflib.get_close_matches(name, valid, n=1, cutoff=0.5)
    hint = f" (did you mean '{close[0]}'?)" if close else f" (valid: {', '.join(valid)})"
    return InputError(
        f"unknown {what} '{name}'{hint}",
        source=item.source,
        key=key,
        line=item.key_line or item.line,
    )


def build(cls: type[T], item: Item, key: str = "") -> T:
    """Build dataclass ``cls`` from a mapping Item, strictly.

    Fields are scalars (``bool``, ``int``, ``float``, ``str``), ``X | None``, nested dataclasses,
    tuples (``tuple[X, ...]`` from a list, ``tuple[X, Y]`` from a list of two) or ``Item`` (the
    raw YAML, for the caller to read). Fields that are not ``init`` are no keys. A ``ValueError``
    of the class's ``__post_init__`` (a rule across fields) becomes an error at ``key``.
    """
    if not item.is_mapping():
        raise fail("expected a mapping of settings", item, key or "<top>")
    hints = typing.get_type_hints(cls)
    by_yaml = {yaml_key(f.name): f for f in fields(cls) if f.init}  # type: ignore[arg-type]
    for name, child in item.value.items():
        if name not in by_yaml:
            raise unknown(name, child, f"{key}.{name}" if key else name, by_yaml)
    values: dict[str, Any] = {}
    for ykey, f in by_yaml.items():
        path = f"{key}.{ykey}" if key else ykey
        if ykey in item.value:
            values[f.name] = _convert(hints[f.name], item.value[ykey], path, f.metadata)
        elif f.default is MISSING and f.default_factory is MISSING:
            raise fail(f"missing key '{ykey}'", item, path)
    try:
        return cls(**values)
    except ValueError as exc:
        raise fail(str(exc), item, key or "<top>") from None


def _convert(tp: Any, item: Item, key: str, meta: typing.Mapping[str, Any]) -> Any:
    """The value of ``item`` as type ``tp``; ``meta``: the field's range (for a tuple, of each
    item)."""
    if tp is Item:
        return item
    if is_dataclass(tp):
        return build(typing.cast(type, tp), item, key)
    origin = typing.get_origin(tp)
    if origin in (types.UnionType, typing.Union):
        if item.value is None:
            return None
        (tp,) = (a for a in typing.get_args(tp) if a is not type(None))
        return _convert(tp, item, key, meta)
    if origin is tuple:
        return _convert_tuple(typing.get_args(tp), item, key, meta)
    value = _convert_scalar(tp, item, key)
    if key.endswith("_deg"):  # a *_rad field
        value = math.radians(value)
    _check_range(value, meta, item, key)
    return value


def _convert_tuple(
    args: tuple[Any, ...], item: Item, key: str, meta: typing.Mapping[str, Any]
) -> tuple[Any, ...]:
    variadic = len(args) == 2 and args[1] is Ellipsis
    if not isinstance(item.value, list) or not (variadic or len(item.value) == len(args)):
        size = "a list" if variadic else f"a list of {len(args)}"
        raise fail(f"expected {size}, got {_got(item.value)}", item, key)
    kinds = [args[0]] * len(item.value) if variadic else list(args)
    return tuple(
        _convert(tp, child, f"{key}[{i}]", meta)
        for i, (tp, child) in enumerate(zip(kinds, item.value, strict=True))
    )


def _leaf(root: Item, *path: str) -> Item:
    item = root
    for name in path:
        item = item.value[name]
    return item


def _check_clocks(config: Config, root: Item) -> None:
    ph = config.physics
    checks = (
        ("control_rate_hz", ph.control_rate_hz, ph.camera_rate_hz, "camera_rate_hz"),
        ("physics_rate_hz", ph.physics_rate_hz, ph.control_rate_hz, "control_rate_hz"),
    )
    default = str(DEFAULT_CONFIG_PATH)
    for name, rate, base, base_name in checks:
        if rate % base:
            # blame the value the user set rather than the default it clashes with
            leaf, key = _leaf(root, "physics", name), name
            other = _leaf(root, "physics", base_name)
            if leaf.source == default and other.source != default:
                leaf, key = other, base_name
            raise fail(
                f"physics.{name} = {rate} Hz is not a whole multiple of "
                f"physics.{base_name} = {base} Hz",
                leaf,
                f"physics.{key}",
            )


def league_preset_path(league: str) -> Path:
    """The preset file of ``league`` (its field, team size and laws over the default)."""
    return LEAGUES_DIR / f"{league}.yaml"


def with_league(root: Item) -> Item:
    """``root`` with its league's preset in place of the defaults it still has: a value any file
    or scenario set keeps winning over the preset, which wins over ``default.yaml``."""
    league = root.value.get("league") if root.is_mapping() else None
    if league is None or not isinstance(league.value, str) or league.value not in LEAGUES:
        return root  # no league, or one the build below reports
    path = league_preset_path(league.value)
    if not path.is_file():
        return root
    return _under(root, load_yaml(path), str(DEFAULT_CONFIG_PATH))


def _under(root: Item, preset: Item, default: str) -> Item:
    """``root`` with each leaf of ``preset`` put where root's value came from ``default``."""
    if not (root.is_mapping() and preset.is_mapping()):
        return preset if root.source == default else root
    merged = dict(root.value)
    for name, item in preset.value.items():
        merged[name] = _under(root.value[name], item, default) if name in merged else item
    return Item(merged, root.source, root.line, root.key_line)


def config_from_item(root: Item) -> Config:
    """Build and cross-check a Config from a merged Item tree (its league's preset applied)."""
    root = with_league(root)
    config = build(Config, root)
    _check_clocks(config, root)
    return config


def load_config_item(*override_paths: str | Path, base: str | Path | None = None) -> Item:
    """The default config merged with each override file in turn, origins kept."""
    root = load_yaml(base or DEFAULT_CONFIG_PATH)
    for path in override_paths:
        root = merge(root, load_yaml(path))
    return root


def load_config(*override_paths: str | Path, base: str | Path | None = None) -> Config:
    """Load ``configs/default.yaml`` (or ``base``) overridden key by key by each file given."""
    return config_from_item(load_config_item(*override_paths, base=base))


def default_config() -> Config:
    """The default settings (cached: a Config is immutable)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = load_config()
    return _DEFAULT


_DEFAULT: Config | None = None
