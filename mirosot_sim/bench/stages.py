"""Where a tick's wall time goes: each stage of ``Match.tick`` timed (microseconds per tick).

Used by ``bench match --stages`` and ``bench env --stages``. Each stage is a method of one of the
match's parts (the camera, the estimator, the world, the referee, the pilots, the match itself),
wrapped on that *instance* in a ``perf_counter`` timer, so nothing outside the one match is
touched; a timer costs about 0.2 us a call, the figures include it. ``Match.reset`` builds new
parts: :class:`StageTimers` installs its timers on a match's parts again with :meth:`install`.
Wall time on purpose: this is a benchmark, not part of a match.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mirosot_sim.match.loop import Match

#: The stages that model the world the teams play in, whoever plays: the physics, the truth read
#: out of it, the camera, the estimator and the referee (the parts an env with vision, physics
#: and rules cannot leave out).
WORLD_STAGES = ("physics", "snapshot", "camera", "estimator", "referee")


class StageTimers:
    """Seconds spent in each stage of the tick of the matches it is installed on."""

    def __init__(self) -> None:
        self.spent: dict[str, float] = {}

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
        """Time every stage of ``match``'s tick; call it again after a ``reset`` (new parts)."""
        self.timed(match.camera, "observe", "camera")
        self.timed(match.estimator, "update", "estimator")
        self.timed(match, "_decide", "decision")
        for pilot in match.pilots.values():
            self.timed(pilot, "drive", "pilots")
        self.timed(match.world, "set_wheel_target_lists", "drive")
        self.timed(match.world, "step_tick", "physics")
        self.timed(match.world, "snapshot", "snapshot")
        self.timed(match.referee, "observe", "referee")
        self.timed(match, "_observe", "observers")

    def per_tick(self, wall_s: float, ticks: int) -> dict[str, float]:
        """Microseconds per tick of each stage, largest first, then ``other`` (the loop itself
        and whatever no stage covers, of ``wall_s``) and ``total``."""
        ticks = max(ticks, 1)
        spent = sorted(self.spent.items(), key=lambda kv: -kv[1])
        out = {k: round(1e6 * v / ticks, 1) for k, v in spent}
        out["other"] = round(1e6 * (wall_s - sum(self.spent.values())) / ticks, 1)
        out["total"] = round(1e6 * wall_s / ticks, 1)
        return out
