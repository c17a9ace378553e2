"""One team's commands at each camera tick: its strategy's, or an external team's orders (given
through ``Match.step``), checked where they enter, with the script's commands on top, turned
into field-frame commands (a ``HitBall`` aimed at the intercept point now).

A strategy's ``decide`` runs within the decide budget (:mod:`mirosot_sim.match.budget`); a bad
command, a ``decide`` that raises or one that runs over the budget is a
:class:`~mirosot_sim.strategy.faults.StrategyError` naming the team, the strategy, the robot and
the tick. A team decides in its own frame (own goal at -x): the away frame's commands are
mirrored into the field frame here.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from mirosot_sim.errors import quote
from mirosot_sim.match.budget import DecideBudget, DecideTimeout
from mirosot_sim.strategy.actions import Striker
from mirosot_sim.strategy.base import Strategy, TeamView
from mirosot_sim.strategy.commands import (
    COMMAND_TYPES,
    Command,
    CommandLimits,
    HitBall,
    command_problem,
    mirrored,
)
from mirosot_sim.strategy.faults import StrategyError


class TeamController:
    """The commands of ``team`` (its robots: ``robot_ids``) each tick.

    ``strategies``: the match's strategies by team (read at each tick: a team without one is
    external, commanded by :meth:`give`); ``strategy_name``: the scenario's name for it, for
    errors. ``strikers``: each robot's :class:`Striker`, which aims its ``HitBall`` commands.
    """

    def __init__(
        self,
        team: str,
        robot_ids: Sequence[str],
        strategies: Mapping[str, Strategy],
        strategy_name: str,
        limits: CommandLimits,
        budget: DecideBudget,
    ) -> None:
        self.team = team
        self.robot_ids = list(robot_ids)
        self.own = frozenset(robot_ids)
        self.strategies = strategies
        self.strategy_name = strategy_name
        self.limits = limits
        self.budget = budget
        #: An external team's standing commands, by robot (own frame), as ``give`` gave them.
        self.orders: dict[str, Command] = {}
        self.strikers = {rid: Striker() for rid in robot_ids}

    @property
    def external(self) -> bool:
        """Whether the team's commands come from outside (no strategy of its own)."""
        return self.team not in self.strategies

    def give(self, robot_id: str, command: Command) -> None:
        """An external team's new standing order for ``robot_id`` (own frame; :meth:`check`
        it first)."""
        self.orders[robot_id] = command

    def check(self, robot_id: str, command: object, tick: int) -> None:
        """``TypeError`` / ``ValueError`` when ``command`` may not be ``robot_id``'s order."""
        if command.__class__ not in COMMAND_TYPES and not isinstance(command, Command):
            raise TypeError(
                f"the command for {robot_id} must be one of mirosot_sim.strategy.commands, "
                f"not {type(command).__name__}"
            )
        problem = command_problem(command, self.limits)
        if problem is not None:
            raise ValueError(f"the command for {robot_id} at tick {tick}: {problem}")

    def commands(
        self,
        out: dict[str, Command],
        view_of: Callable[[], TeamView],
        away: bool,
        forced: Callable[[str], Command | None] | None,
        tick: int,
        t_s: float,
    ) -> None:
        """This tick's commands of the team's robots into ``out`` (field frame).

        ``view_of``: the team's view now (built only when it is read); ``away``: the team
        decides in the away frame; ``forced``: the script's command (field frame) for a robot
        it commands (``None``: no script command now).
        """
        view: TeamView | None = None  # an external team's is built only to aim a hit
        if self.team in self.strategies:
            view = view_of()
            decided = self.decided(view, tick, t_s)
        else:
            decided = dict(self.orders)
        if forced is not None:  # script commands are in the field frame
            for rid in self.robot_ids:
                command = forced(rid) if rid in self.own else None
                if command is not None:
                    decided[rid] = mirrored(command) if away else command
        strikers = self.strikers
        for rid in self.robot_ids:
            cmd = decided.get(rid)
            if cmd is None:
                continue
            if isinstance(cmd, HitBall):
                if view is None:
                    view = view_of()
                cmd = strikers[rid].resolve(view, view.robot(rid), cmd)
            out[rid] = mirrored(cmd) if away else cmd

    def decided(self, view: TeamView, tick: int, t_s: float) -> dict[str, Command]:
        """The team's strategy's commands this tick (own frame), checked."""
        decide = self.strategies[self.team].decide
        try:
            decided = self.budget.call(decide, view)
        except DecideTimeout as exc:
            raise self.failure(exc, tick, t_s, "timeout", str(exc)) from None
        except Exception as exc:  # a user's strategy: report it, do not crash the caller
            raise self.failure(exc, tick, t_s) from exc
        if decided.__class__ is not dict and not isinstance(decided, Mapping):
            raise self.failure(
                None,
                tick,
                t_s,
                "command",
                f"decide returned {type(decided).__name__} {quote(decided)}, "
                "not a mapping of robot id -> command",
            )
        orders = dict(decided)
        own, limits = self.own, self.limits
        for rid, cmd in orders.items():
            if rid not in own:
                mine = ", ".join(self.robot_ids)
                raise self.failure(
                    None, tick, t_s, "command", f"{quote(rid)} is not one of its robots ({mine})"
                )
            problem = command_problem(cmd, limits)
            if problem is not None:
                raise self.failure(None, tick, t_s, "command", problem, rid)
        return orders

    def failure(
        self,
        error: BaseException | None,
        tick: int,
        t_s: float,
        kind: str = "raised",
        detail: str = "",
        robot: str | None = None,
    ) -> StrategyError:
        """The error that ends the match: the team's strategy failed at ``tick``."""
        return StrategyError(
            self.team,
            self.strategy_name,
            error,
            kind=kind,
            detail=detail,
            robot=robot,
            tick=tick,
            t_s=t_s,
            where=written_at(self.strategies[self.team].decide),  # when no frame is the author's
        )


def written_at(function: Any) -> str:
    """``file.py:line`` where a (bound) function is defined ("" when unknown)."""
    code = getattr(getattr(function, "__func__", function), "__code__", None)
    if code is None:
        return ""
    return f"{Path(code.co_filename).name}:{code.co_firstlineno}"
