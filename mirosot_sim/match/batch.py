"""Many matches of one scenario in one process, played tick by tick together: ``MatchBatch``.

A batch has ``size`` slots, each a full :class:`~mirosot_sim.match.loop.Match` with its own seed
(``matches[b]``: its whole public API). ``step`` plays one camera tick of every active slot in
the phases of the match loop (docs/design.md, "Many matches in one process"):

- before physics, per slot: the script's commands due, the teams' decisions, the pilots (wheel
  speed set-points, m/s), the drive (the set-points to the worlds: once over the batch when
  every slot plays, :meth:`WorldBatch.set_wheel_target_lists`);
- physics, once over the batch: :meth:`WorldBatch.step_tick` of the active slots;
- after physics: the snapshots (:meth:`WorldBatch.snapshots`), the referee per slot (its
  decision and placements: a placed slot's snapshot is taken again), the camera and the
  estimator once over the batch (:meth:`CameraBatch.observe`, :meth:`EstimatorBatch.update`),
  then per slot the views, the digest and statistics, the expectations and the observers.

A single ``Match`` is a batch of one inside, played by the same phases, so each slot of a batch
plays bit for bit as a single ``Match`` with its seed: every batched stage gives a slot exactly
the bits that slot alone gets. ``active`` (one bool a slot, ``None``: all) leaves an inactive
slot untouched; ``Match.step`` on a slot of a larger batch steps that slot alone. A strategy's
error ends its slot's match only (``matches[b].failure``); an argument that ``Match.step``
would refuse is refused for the whole batch before anything changes, the error naming the slot.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from numbers import Integral

from mirosot_sim.match.arguments import check_seed
from mirosot_sim.match.loop import Match, MatchOverError, Observer, Orders, Step
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.physics.batch import WorldBatch
from mirosot_sim.strategy.commands import Command
from mirosot_sim.strategy.faults import StrategyError
from mirosot_sim.vision.batch import CameraBatch, EstimatorBatch

__all__ = ["MatchBatch"]

#: A slot's match whose strategy failed this tick, with the error.
Failure = tuple[Match, StrategyError]


#: What tells a stage to no one (no stage hook or stage observer): a builtin that ignores what
#: it reads, called ten times a tick: cheaper than a Python function doing nothing.
_UNSTAGED: Callable[[str], object] = len


def _in_slot(error: Exception, slot: int) -> Exception:
    """``error`` with its message naming the slot it is about."""
    error.args = (f"slot {slot}: {error}",)
    return error


class MatchBatch:
    """``size`` matches of ``scenario``, slot ``b`` with seed ``seeds[b]``, stepped together.

    ``external_teams`` and ``duration_s`` as for ``Match`` (the same for every slot);
    ``observers_of(b)``: slot ``b``'s observers (none when not given).
    """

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
        if not isinstance(size, Integral) or isinstance(size, bool) or int(size) < 1:
            raise ValueError(f"size must be a whole number >= 1, got {size!r}")
        size = int(size)
        seeds = list(seeds)
        if len(seeds) != size:
            raise ValueError(f"seeds: a batch of {size} needs {size} seeds, got {len(seeds)}")
        checked = [check_seed(seed, f"seeds[{b}]") for b, seed in enumerate(seeds)]
        external = tuple(external_teams)
        self._build(scenario, size)
        #: Slot ``b``'s match: the whole public ``Match`` API.
        self.matches: list[Match] = [
            Match._in_slot(
                self,
                b,
                scenario,
                seed=checked[b],
                duration_s=duration_s,
                observers=observers_of(b) if observers_of is not None else (),
                external_teams=external,
            )
            for b in range(size)
        ]

    def _build(self, scenario: Scenario, size: int) -> None:
        cfg = scenario.config
        self.scenario = scenario
        self.size = size
        #: The slots' worlds, cameras and estimators, renewed when a slot's match (re)starts.
        self.worlds = WorldBatch(cfg, scenario.robot_ids, size)
        self.cameras = CameraBatch(cfg.vision, size)
        dt_s = 1.0 / cfg.physics.camera_rate_hz
        self.estimators = EstimatorBatch(cfg.vision, dt_s, scenario.robot_ids, size)
        self._hooks: list[Callable[[str], None]] = []

    @classmethod
    def _of_one(cls, match: Match) -> MatchBatch:
        """The batch of one inside a single ``Match`` (which builds itself in slot 0)."""
        batch = cls.__new__(cls)
        batch._build(match.scenario, 1)
        batch.matches = [match]
        return batch

    # --- the public API ---------------------------------------------------------------------
    @property
    def done(self) -> list[bool]:
        """Each slot's ``Match.done``."""
        return [m.done for m in self.matches]

    def add_stage_hook(self, hook: Callable[[str], None]) -> None:
        """``hook(stage)`` once per batch tick as each stage begins (the names of
        :data:`~mirosot_sim.match.loop.STAGES`, ``"end"`` last), for a timer of what each stage
        costs the whole batch (a per-slot stage spans every slot)."""
        self._hooks.append(hook)

    def reset(self, b: int, seed: int | None = None) -> Step:
        """Slot ``b``'s ``Match.reset(seed)``: its world, camera and estimator renewed."""
        match = self.matches[self._slot(b)]
        try:
            return match.reset(seed)
        except (TypeError, ValueError) as error:
            raise _in_slot(error, b) from None

    def step(
        self,
        commands: Sequence[Mapping[str, Command] | None],
        active: Sequence[bool] | None = None,
    ) -> list[Step | None]:
        """One camera tick of each active slot (``active``: one bool a slot, ``None``: all),
        ``commands[b]`` given to slot ``b`` as to ``Match.step``; returns each active slot's
        ``Step`` (``None`` for an inactive one).

        Each active slot gets ``Match.step``'s checks first: a slot whose match is over
        (:class:`MatchOverError`) or whose commands ``Match.step`` would refuse is an error
        naming the slot, and then no slot has changed. A slot whose strategy fails is over
        (``done``, its error in ``matches[b].failure`` and its result); the others play on.
        """
        playing = self._playing(commands, active)
        orders: list[Orders] = []
        for m in playing:
            try:
                orders.append(m._accepted(commands[m._slot]))
            except (MatchOverError, TypeError, ValueError) as error:
                raise _in_slot(error, m._slot) from None
        out: list[Step | None] = [None] * self.size
        if not playing:
            return out
        firsts = [m._enter(o) for m, o in zip(playing, orders, strict=True)]
        wall0 = time.perf_counter()
        try:
            failed = self._tick(playing)
        except KeyboardInterrupt:
            share = (time.perf_counter() - wall0) / len(playing)
            for m in playing:
                m._interrupted(share)
            raise
        share = (time.perf_counter() - wall0) / len(playing)
        for m in playing:
            m._wall_s += share
        for m, failure in failed:
            m._fail(failure)
        for m, first in zip(playing, firsts, strict=True):
            out[m._slot] = m._left(first)
        return out

    def _slot(self, b: object) -> int:
        if not isinstance(b, Integral) or isinstance(b, bool) or not 0 <= int(b) < self.size:
            raise IndexError(f"slot must be one of 0..{self.size - 1}, got {b!r}")
        return int(b)

    def _playing(self, commands: object, active: Sequence[bool] | None) -> list[Match]:
        """The active slots' matches, the arguments' lengths checked."""
        size = self.size
        if isinstance(commands, Mapping) or not hasattr(commands, "__len__"):
            raise TypeError(
                "commands must be a sequence of one mapping of robot ids to commands (or None) "
                f"per slot, got {type(commands).__name__}"
            )
        if len(commands) != size:
            raise ValueError(
                f"commands: a batch of {size} needs {size} entries, got {len(commands)}"
            )
        if active is None:
            return list(self.matches)
        if len(active) != size:
            raise ValueError(f"active: a batch of {size} needs {size} flags, got {len(active)}")
        return [m for m, on in zip(self.matches, active, strict=True) if on]

    # --- one tick of some slots, phase by phase ---------------------------------------------
    def _tick(self, matches: Sequence[Match]) -> list[Failure]:
        """One camera tick of ``matches`` (distinct slots of this batch); returns the slots whose
        strategy failed (they did not play the tick: its decision is where they stopped)."""
        if len(matches) == 1 and not self._hooks:  # a match alone: its own observers only
            one = matches[0]
            tell = one._stage if one._staged else _UNSTAGED
        else:
            tell = self._teller(matches)
        playing, failed = self._before_physics(matches, tell)
        if playing:
            self._physics_and_after(playing, tell)
        return failed

    def _before_physics(
        self, matches: Sequence[Match], tell: Callable[[str], object]
    ) -> tuple[Sequence[Match], list[Failure]]:
        """Per slot: the script's commands due, the teams' decisions, the pilots' wheel
        set-points, the drive. Returns the slots that play on and those whose strategy failed."""
        for m in matches:
            for c in m.timeline.due(m.world.time_s):  # the script's commands due now
                m._script(c)
        tell("decision")
        playing = matches
        commands: list[dict[str, Command]] = []
        failed: list[Failure] = []
        for m in matches:
            try:
                commands.append(m._decide())
            except StrategyError as error:
                failed.append((m, error))
        if failed:
            gone = [m for m, _ in failed]
            playing = [m for m in matches if m not in gone]
        tell("pilots")
        wheels = []
        for k, m in enumerate(playing):
            wheels.append(m._wheel_targets(commands[k]))
        tell("drive")
        if len(playing) == self.size > 1:  # every world: one set of numpy calls, by slot
            lefts: list[list[float]] = [[]] * self.size
            rights: list[list[float]] = [[]] * self.size
            for k, m in enumerate(playing):
                lefts[m._slot], rights[m._slot] = wheels[k]
            self.worlds.set_wheel_target_lists(lefts, rights)
        else:
            for k, m in enumerate(playing):
                left, right = wheels[k]
                m.world.set_wheel_target_lists(left, right)
        return playing, failed

    def _physics_and_after(self, playing: Sequence[Match], tell: Callable[[str], object]) -> None:
        """The physics over the playing slots, their snapshots, the referee per slot, the
        camera and the estimator over the slots, then per slot the views and the observers."""
        tell("physics")
        active = None if len(playing) == self.size else self._mask(playing)
        goal_sides = self.worlds.step_tick(active)
        tell("snapshot")
        snaps = self.worlds.snapshots(active)
        tell("referee")
        for m in playing:
            b = m._slot
            snap = snaps[b]
            assert snap is not None  # an active slot's
            snaps[b] = m._judge(snap, goal_sides[b])
        tell("camera")
        detections = self.cameras.observe(snaps, active)
        tell("estimator")
        estimates = self.estimators.update(detections, active)
        for m in playing:
            b = m._slot
            det, estimate = detections[b], estimates[b]
            assert det is not None and estimate is not None  # an active slot's
            m._saw(det, estimate)
        tell("observers")
        for m in playing:
            m._observed(m.snapshot)
        tell("end")

    def _mask(self, playing: Sequence[Match]) -> list[bool]:
        flags = [False] * self.size
        for m in playing:
            flags[m._slot] = True
        return flags

    def _teller(self, matches: Sequence[Match]) -> Callable[[str], object]:
        """What tells each stage as it begins: the batch's hooks, then each slot's stage
        observers (``Match``'s ``_stage``); :data:`_UNSTAGED` when there is no one to tell."""
        hooks = self._hooks
        staged = [m for m in matches if m._staged]
        if not hooks and not staged:
            return _UNSTAGED

        def tell(stage: str) -> None:
            for hook in hooks:
                hook(stage)
            for m in staged:
                m._stage(stage)

        return tell
