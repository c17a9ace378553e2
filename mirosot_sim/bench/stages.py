"""Where a tick's wall time goes: each stage of ``Match.tick`` timed (microseconds per tick).

Used by ``bench match --stages`` and ``bench env --stages``. :class:`StageTimers` is a stage
observer of the match (``Match.add_observer``; :data:`~mirosot_sim.match.loop.STAGES`): the match
tells it when each stage begins, and the time until the next one is that stage's. Nothing of
the match is patched; the observer stays with the match across ``Match.reset``. A mark costs
about 0.2 us; the figures include it. Wall time on purpose: this is a benchmark, not part of a
match. :meth:`StageTimers.timed` times one method of any object (the env's ``Match.step``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match, MatchResult
    from mirosot_sim.physics.snapshot import Snapshot

#: The stages that model the world the teams play in, whoever plays: the physics, the truth read
#: out of it, the camera, the estimator and the referee (the parts an env with vision, physics
#: and rules cannot leave out).
WORLD_STAGES = ("physics", "snapshot", "camera", "estimator", "referee")


class StageTimers:
    """Seconds spent in each stage of the tick of the matches it is installed on."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = {}
        self._stage: str | None = None  # the stage under way, since ``_t0`` (perf_counter s)
        self._t0 = 0.0

    def timed(self, owner: Any, name: str, stage: str) -> None:
        """Time ``owner.name`` (a bound method, wrapped on the instance) as ``stage``; once: a
        method already timed is left as it is."""
        call: Callable[..., Any] = getattr(owner, name)
        spent = self.spent
        if getattr(call, "timed_stage", None) is not None:
            return
        spent.setdefault(stage, 0.0)

        def wrapper(*a: Any, **k: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return call(*a, **k)
            finally:
                spent[stage] += time.perf_counter() - t0

        wrapper.timed_stage = stage  # type: ignore[attr-defined]
        setattr(owner, name, wrapper)

    def install(self, match: Match) -> None:
        """Time every stage of ``match``'s tick from its next tick (again: nothing more)."""
        match.add_observer(self)

    # --- the stage observer -------------------------------------------------------------------
    def on_stage(self, match: Match, stage: str) -> None:
        now = time.perf_counter()
        if self._stage is not None:
            self.spent[self._stage] = self.spent.get(self._stage, 0.0) + now - self._t0
        self._stage = None if stage == "end" else stage
        self._t0 = now

    def on_start(self, match: Match) -> None:
        self._stage = None

    def on_tick(self, match: Match, snapshot: Snapshot) -> None:
        pass

    def on_end(self, match: Match, result: MatchResult) -> None:
        pass

    def per_tick(self, wall_s: float, ticks: int) -> dict[str, float]:
        """Microseconds per tick of each stage, largest first, then ``other`` (the loop itself
        and whatever no stage covers, of ``wall_s``) and ``total``."""
        ticks = max(ticks, 1)
        spent = sorted(self.spent.items(), key=lambda kv: -kv[1])
        out = {k: round(1e6 * v / ticks, 1) for k, v in spent}
        out["other"] = round(1e6 * (wall_s - sum(self.spent.values())) / ticks, 1)
        out["total"] = round(1e6 * wall_s / ticks, 1)
        return out
