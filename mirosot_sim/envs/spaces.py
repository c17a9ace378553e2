"""The envs' action space: a Gymnasium ``Box`` whose ``sample()`` is cheap.

``gymnasium.spaces.Box.sample`` sorts every entry by the kind of its interval (bounded, bounded
on one side, unbounded) with boolean masks and draws each kind on its own: about 15-20
microseconds a call for a 6-entry box, as much as a tenth of an env step, paid by every agent
that explores with random actions. :class:`ActionBox` is the same ``Box`` (same bounds, shape,
dtype, equality and generator) whose ``sample()``, when every entry is bounded on both sides,
draws the same numbers in one pass: ``Box.sample`` calls the generator's ``uniform(low, high)``,
which is ``low + (high - low) * u`` with ``u`` the generator's next double per entry, and
``random()`` draws exactly those ``u``. A seeded ``ActionBox`` thus gives, sample for sample,
the vectors a seeded ``Box`` gives (the tests check it). Anything else (a mask, a probability,
an unbounded entry, an integer dtype) is ``Box.sample``'s.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt


class ActionBox(gym.spaces.Box):
    """A ``Box`` whose samples are ``Box.sample``'s, drawn in a few numpy calls (module doc)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        low = self.low.astype(np.float64)
        self._low64 = low
        self._range64 = self.high.astype(np.float64) - low  # as Generator.uniform's high - low
        self._uniform = (
            self.dtype.kind == "f"
            and bool(np.all(self.bounded_below & self.bounded_above))
            and bool(np.all(np.isfinite(self._range64)))
        )

    def sample(self, mask: None = None, probability: None = None) -> npt.NDArray[Any]:
        if not self._uniform or mask is not None or probability is not None:
            return super().sample(mask, probability)
        drawn = self.np_random.random(self.shape)
        drawn *= self._range64
        drawn += self._low64
        return drawn.astype(self.dtype)
