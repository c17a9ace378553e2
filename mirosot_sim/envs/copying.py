"""Copies of an env (``pickle``, ``copy.deepcopy``, what vector envs and RL libraries do): an env
is rebuilt from its constructor's options and brought to the same state by playing its episode
again: the match's seed and the actions given since the reset, in order.

A physics world cannot be copied (pymunk's space holds C data and contact state that no export
restores exactly), but a match is deterministic: the same scenario, seed and actions give the
same snapshots to the bit, so the copy is the env, and both go on alike from there. A copy
costs a reset and one step per step played so far; the env keeps each step's action for it (a
copy of the array: a few hundred bytes a step). What is not copied: an open ``human`` window
(the copy opens its own when it renders).
"""

from __future__ import annotations

from typing import Any


class ReplayCopy:
    """Mixin: ``__reduce__`` from the constructor's arguments and the episode so far. The env
    sets ``_init_args`` (positional scenario, keyword options) in ``__init__``, ``_episode``
    (the match seed, the actions) at each reset and step, and implements ``_copy_extra`` /
    ``_restore`` for what else it keeps (its random generator, ...)."""

    _init_args: tuple[Any, dict[str, Any]]
    _episode: tuple[int, list[Any]] | None = None

    def __reduce__(self) -> tuple[Any, ...]:
        scenario, kwargs = self._init_args
        return (_rebuild, (type(self), scenario, kwargs, self._episode, self._copy_extra()))

    def _copy_extra(self) -> Any:
        return None

    def _replay(self, seed: int, actions: list[Any]) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _restore(self, extra: Any) -> None:
        pass


def _rebuild(
    cls: type[ReplayCopy],
    scenario: Any,
    kwargs: dict[str, Any],
    episode: tuple[int, list[Any]] | None,
    extra: Any,
) -> ReplayCopy:
    env = cls(scenario, **kwargs)  # type: ignore[call-arg]
    if episode is not None:
        seed, actions = episode
        env._replay(seed, actions)
    env._restore(extra)
    return env
