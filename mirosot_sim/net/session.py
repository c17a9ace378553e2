"""The server's view of one match: the stepping API of :class:`~mirosot_sim.match.loop.Match`
and the few things around it the network needs (the camera's last frame, placements, events).

Everything here is simulated time and field frame; the network layer never reaches further
into the match than this class does.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from mirosot_sim.match.events import Event
from mirosot_sim.match.loop import Match, MatchResult, StrategyError
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.commands import Command


class MatchSession:
    """One match with ``external`` teams commanded from outside, stepped one tick at a time."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        external: Sequence[str],
        seed: int | None = None,
        duration_s: float | None = None,
        observers: Iterable[Any] = (),
    ) -> None:
        self.match = Match(
            scenario,
            seed=seed,
            duration_s=duration_s,
            observers=observers,
            external_teams=tuple(external),
        )
        self.config = self.match.config
        self.robot_ids = self.match.robot_ids
        self.referee = self.match.referee
        self._initial = list(self.match.events)
        self.ticks = 0
        self.done = False

    # --- the match's state ------------------------------------------------------------------
    @property
    def snapshot(self) -> Snapshot:
        return self.match.snapshot

    @property
    def detections(self) -> Any:
        """The camera frame the teams see now."""
        return self.match.detections

    @property
    def estimate(self) -> Any:
        """The filtered estimate (field frame) the teams decide from now."""
        return self.match.estimate

    @property
    def score(self) -> dict[str, int]:
        return self.referee.score

    @property
    def t_s(self) -> float:
        return self.match.world.time_s

    @property
    def half(self) -> int:
        return self.referee.half

    # --- stepping ---------------------------------------------------------------------------
    def initial_events(self) -> list[Event]:
        """The events of the set-up (the first kick-off)."""
        return self._initial

    def step(self, commands: Mapping[str, Command]) -> list[Event]:
        """One camera tick; the events it produced."""
        try:
            step = self.match.step(commands)
        except StrategyError:  # the match is over, with the error in its result
            self.done = True
            return []
        self.ticks += 1
        self.done = step.done
        return list(step.events)

    def finish(self, error: str | None = None) -> MatchResult:
        """The result so far, ``error`` saying why it stopped early; observers get their end
        when the match did not reach it by itself."""
        result = self.match.result()
        if error is not None and result.error is None:
            result = dataclasses.replace(result, error=error)
        if self.ticks and not self.match.done:  # started (on_start), not ended by itself
            for o in self.match.observers:
                o.on_end(self.match, result)
        return result

    # --- changes from the network -----------------------------------------------------------
    def place(
        self,
        robots: Mapping[str, tuple[float, float, float]],
        ball: tuple[float, float, float, float] | None,
    ) -> None:
        """Put robots (at rest) and the ball (with its velocity) where a team said."""
        self.match.place(robots, ball)

    def hold(self, robot_ids: Iterable[str]) -> None:
        """These robots stand, whatever they are commanded, until :meth:`release`."""
        self.match.hold(robot_ids)

    def release(self) -> None:
        """Every held robot follows its commands again."""
        self.match.release()

    def record(self, event: Event) -> None:
        """Add an event of the network's (placement, replacement) to the match's record."""
        self.match.add_event(event)
