"""STAND-IN for issue 30's ``MatchBatch`` (owner: the match-batch branch; its file wins at merge).

``size`` matches of one scenario stepped together, with the names of the issue-30 contract: this
stand-in simply loops single :class:`~mirosot_sim.match.loop.Match` objects, so each slot is
exactly a single match of its seed. Nothing is batched here; it exists so that the vector env
(:mod:`mirosot_sim.envs.vector`) can be written and tested against the contract's API.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

from mirosot_sim.match.loop import Match, MatchResult, Observer, Step
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.commands import Command


class _StageRelay:
    """A stage observer of one match that tells the batch's hooks (the stand-in's way)."""

    def __init__(self, hooks: list[Callable[[str], None]]) -> None:
        self.hooks = hooks

    def on_stage(self, match: Match, stage: str) -> None:
        for hook in self.hooks:
            hook(stage)

    def on_start(self, match: Match) -> None:
        pass

    def on_tick(self, match: Match, snapshot: Snapshot) -> None:
        pass

    def on_end(self, match: Match, result: MatchResult) -> None:
        pass


class MatchBatch:
    """``size`` matches of ``scenario``, slot ``b`` seeded with ``seeds[b]`` (stand-in: a loop)."""

    def __init__(
        self,
        scenario: Scenario,
        size: int,
        *,
        seeds: Sequence[int],
        external_teams: Iterable[str] = (),
        duration_s: float | None = None,
        observers_of: Callable[[int], Iterable[Observer]] | None = None,
    ) -> None:
        if len(seeds) != size:
            raise ValueError(f"a batch of {size} matches needs {size} seeds, got {len(seeds)}")
        external = tuple(external_teams)
        self.size = size
        self._hooks: list[Callable[[str], None]] = []
        self._relay = _StageRelay(self._hooks)
        self.matches: list[Match] = [
            Match(
                scenario,
                seed=seeds[b],
                duration_s=duration_s,
                observers=observers_of(b) if observers_of is not None else (),
                external_teams=external,
            )
            for b in range(size)
        ]

    def add_stage_hook(self, hook: Callable[[str], None]) -> None:
        """``hook(stage)`` as each stage of a tick begins (the stand-in tells it per match)."""
        if not self._hooks:
            for match in self.matches:
                match.add_observer(self._relay)
        self._hooks.append(hook)

    def reset(self, b: int, seed: int | None = None) -> Step:
        return self.matches[b].reset(seed)

    def step(
        self,
        commands: Sequence[Mapping[str, Command] | None],
        active: Sequence[bool] | None = None,
    ) -> list[Step | None]:
        if len(commands) != self.size:
            raise ValueError(f"commands for {self.size} matches, got {len(commands)}")
        out: list[Step | None] = []
        for b, match in enumerate(self.matches):
            if active is not None and not active[b]:
                out.append(None)
                continue
            try:
                out.append(match.step(commands[b]))
            except (ValueError, TypeError) as exc:
                raise type(exc)(f"match {b}: {exc}") from None
        return out
