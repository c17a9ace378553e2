"""Watching an env's match with no agent team: both teams play their strategies and the frames
are the renderer's (``parallel_env(teams=(), render_mode=...)``)."""

from __future__ import annotations

import numpy as np
import pytest

from mirosot_sim.envs import parallel_env


def test_a_match_with_no_agents_can_be_watched() -> None:
    pytest.importorskip("pygame")
    env = parallel_env(teams=(), render_mode="rgb_array", max_episode_s=0.5)
    obs, infos = env.reset(seed=3)
    assert env.agents == [] and obs == {} and infos == {}
    first = env.render()
    steps = 0
    while not env.over:
        env.step({})
        steps += 1
    assert steps == 30  # 0.5 s at 60 Hz
    last = env.render()
    assert isinstance(first, np.ndarray) and first.shape == last.shape  # type: ignore[union-attr]
    assert not np.array_equal(first, last)  # the strategies moved the robots
    with pytest.raises(ValueError, match="none only to watch"):
        parallel_env(teams=())
