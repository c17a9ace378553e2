"""What a batch plays: one :class:`Job` per (scenario, seed), built from the command line.

A job is small, plain data (names, absolute paths, a seed, a duration in simulated seconds), so
it pickles to any worker process or Ray task; the worker loads the scenario itself from its path.
``fingerprint`` is a hash of what a result depends on besides the seed, in four parts
(``fingerprint_parts``): the scenario file's bytes, the config override files' bytes, the
duration override, and the source of the teams' strategies (the files of every strategy module
that is not built in; a package: every ``.py`` file under it). ``--resume`` keeps an earlier
result only when its fingerprint is the same, so an edited scenario or a changed strategy is
played again rather than mixed with stale results, and the parts say what changed.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from mirosot_sim.errors import InputError

#: Where a batch writes results.jsonl and summary.json unless ``--out`` says otherwise.
DEFAULT_OUT_DIR = "batch-out"
#: Seeds played unless ``--seeds`` says otherwise: 0..9, as ``range(0, 10)``.
DEFAULT_SEEDS = range(0, 10)


@dataclass(frozen=True, slots=True)
class Job:
    """One match to play: ``scenario`` (its name, the key of results) with ``seed``."""

    scenario: str
    path: str  # absolute path of the scenario file
    seed: int
    config: tuple[str, ...] = ()  # absolute paths of config override files
    duration_s: float | None = None  # None: the scenario's own duration
    fingerprint: str = ""
    fingerprint_parts: tuple[tuple[str, str], ...] = ()  # (part, hash), see the module
    cwd: str = field(default_factory=os.getcwd)  # the batch's directory: own teams import from it
    #: (side, strategy) pairs that replace the scenario's teams (``compare``); () keeps them
    teams: tuple[tuple[str, str], ...] = ()

    @property
    def key(self) -> tuple[str, int]:
        return (self.scenario, self.seed)


@dataclass(frozen=True, slots=True)
class ScenarioEntry:
    """A scenario of the batch as the parent process sees it: its name, path, and the error
    that stops it loading (then each of its matches is recorded as failed with it)."""

    name: str
    source: str  # the path as the user gave it
    path: str  # absolute
    fingerprint: str
    load_error: str | None = None
    fingerprint_parts: tuple[tuple[str, str], ...] = ()


def parse_seeds(text: str) -> range:
    """``A:B`` -> ``range(A, B)``: seeds A to B-1, with 0 <= A < B."""
    a, sep, b = text.partition(":")
    try:
        if not sep:
            raise ValueError
        start, stop = int(a), int(b)
    except ValueError:
        raise ValueError(f"--seeds must be A:B (seeds A to B-1), got {text!r}") from None
    if start < 0:
        raise ValueError(f"--seeds must start at 0 or more, got {text!r}")
    if stop <= start:
        raise ValueError(f"--seeds A:B needs A < B (seeds A to B-1), got {text!r}")
    return range(start, stop)


#: The parts of a fingerprint, in the order they are hashed, and how a message names them.
FINGERPRINT_PARTS = {
    "scenario": "the scenario file",
    "config": "the --config files",
    "duration_s": "--duration",
    "strategies": "the strategies' source",
}


def _digest(*chunks: bytes) -> str:
    h = hashlib.blake2b(digest_size=8)
    for c in chunks:
        h.update(c)
        h.update(b"\0")
    return h.hexdigest()


def strategy_source_digest(strategies: Sequence[str]) -> str:
    """Hash of the files of every non-built-in strategy module among ``strategies`` (names or
    ``module:Class``); a module that cannot be found hashes as its name."""
    from mirosot_sim.strategy.registry import STRATEGIES

    chunks: list[bytes] = []
    for name in sorted(set(strategies)):
        if name in STRATEGIES:
            continue
        module = name.partition(":")[0]
        chunks.append(module.encode())
        for p in _module_files(module):
            try:
                chunks.append(p.read_bytes())
            except OSError:  # unreadable: the workers will say so when they import it
                chunks.append(str(p).encode())
    return _digest(*chunks)


def _module_files(module: str) -> list[Path]:
    """The source files of a module (a package: every .py file under it), [] when not found."""
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return []
    if spec is None or not spec.origin or not Path(spec.origin).is_file():
        return []
    origin = Path(spec.origin)
    if spec.submodule_search_locations:
        return sorted(origin.parent.rglob("*.py"))
    return [origin]


def fingerprint_parts(
    path: Path, config: Sequence[Path], duration_s: float | None, strategies: Sequence[str] = ()
) -> tuple[tuple[str, str], ...]:
    """The parts of a fingerprint (see FINGERPRINT_PARTS), each a short hash (own strategy
    modules are looked for where a match imports them: beside the scenario, here, sys.path)."""
    if strategies:
        from mirosot_sim.strategy.registry import add_import_dirs

        add_import_dirs((path.parent,))
    return (
        ("scenario", _digest(path.read_bytes())),
        ("config", _digest(*(p.read_bytes() for p in config))),
        ("duration_s", _digest(repr(duration_s).encode())),
        ("strategies", strategy_source_digest(strategies)),
    )


def fingerprint(
    path: Path, config: Sequence[Path], duration_s: float | None, strategies: Sequence[str] = ()
) -> str:
    """Hash of what a match's result depends on besides the seed and the simulator's code."""
    return combine(fingerprint_parts(path, config, duration_s, strategies))


def combine(parts: Sequence[tuple[str, str]]) -> str:
    """The fingerprint of its parts."""
    return _digest(*(f"{k}={v}".encode() for k, v in parts))


def scenario_entries(
    paths: Sequence[str], config: Sequence[str] = (), duration_s: float | None = None
) -> list[ScenarioEntry]:
    """Check the files exist and load each scenario once for its name.

    A missing file (scenario or config) is bad input (``InputError``); a scenario that does not
    validate becomes an entry with ``load_error`` set, named after its file. Two scenarios with
    the same name are bad input: names key the results.
    """
    from mirosot_sim.match.scenario import load_scenario

    config_paths = []
    for c in config:
        p = Path(c)
        if not p.is_file():
            raise InputError("config file not found", source=c, key="--config")
        if not os.access(p, os.R_OK):
            raise InputError("cannot read (permission denied)", source=c, key="--config")
        config_paths.append(p.resolve())
    entries: list[ScenarioEntry] = []
    for source in paths:
        p = Path(source)
        if not p.is_file():
            raise InputError("scenario file not found", source=source)
        absolute = p.resolve()
        if not os.access(absolute, os.R_OK):
            raise InputError("cannot read the scenario file (permission denied)", source=source)
        try:
            scenario = load_scenario(absolute, config_overrides=tuple(config_paths))
        except InputError as exc:
            parts = fingerprint_parts(absolute, config_paths, duration_s)
            entries.append(
                ScenarioEntry(p.stem, source, str(absolute), combine(parts), exc.one_line(), parts)
            )
            continue
        strategies = [t.strategy for t in scenario.teams.values()]
        parts = fingerprint_parts(absolute, config_paths, duration_s, strategies)
        entries.append(
            ScenarioEntry(scenario.name, source, str(absolute), combine(parts), None, parts)
        )
    seen: dict[str, str] = {}
    for e in entries:
        if e.name in seen:
            raise InputError(
                f"scenarios {seen[e.name]} and {e.source} are both named {e.name!r}; "
                "names key the results, rename one",
                source=e.source,
                key="name",
            )
        seen[e.name] = e.source
    return entries


def make_jobs(
    entries: Sequence[ScenarioEntry],
    seeds: range,
    config: Sequence[str] = (),
    duration_s: float | None = None,
) -> list[Job]:
    """Every scenario with every seed, scenario by scenario, seeds in order."""
    config_abs = tuple(str(Path(c).resolve()) for c in config)
    return [
        Job(e.name, e.path, seed, config_abs, duration_s, e.fingerprint, e.fingerprint_parts)
        for e in entries
        for seed in seeds
    ]
