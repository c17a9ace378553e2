"""``MiroSot-v0``: one team of a match as a Gymnasium env (``gymnasium.make("mirosot_sim.envs:
MiroSot-v0", scenario=..., ...)``). The options are documented in ``docs/envs.md`` and on
:class:`MiroSotEnv`; the layouts in :mod:`~mirosot_sim.envs.layout` and
:mod:`~mirosot_sim.envs.actions`, the reward terms in :mod:`~mirosot_sim.envs.rewards`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from mirosot_sim.envs import layout as obs_layout
from mirosot_sim.envs.copying import ReplayCopy
from mirosot_sim.envs.rendering import FrameRenderer, check_render_mode, render_modes
from mirosot_sim.envs.session import (
    TEAMS,
    Session,
    check_render_width,
    options,
    resolve_scenario,
)
from mirosot_sim.envs.spaces import ActionBox
from mirosot_sim.match.scenario import Scenario

#: Seeds a reset draws for its match from the env's generator: [0, MATCH_SEEDS).
MATCH_SEEDS = 2**31 - 1


class MiroSotEnv(ReplayCopy, gym.Env[np.ndarray, np.ndarray]):
    """One team (``team``) of a MiroSot match acts; the other plays its scenario strategy or
    ``opponent``.

    - ``scenario``: a :class:`Scenario`, a scenario file, or None for a full match from the
      kick-off with the default config.
    - ``team``: ``home`` (default) or ``away``; ``opponent``: a strategy name (``idle``,
      ``default``, ``package.module:Class``) for the other team, None for the scenario's.
    - ``action``: ``wheels`` (default), ``velocity`` or ``command``: a flat Box in [-1, 1].
    - ``observation``: ``estimate`` (default: the vision estimate the team would decide from)
      or ``truth``; a flat float32 Box in [-1, 1], in the team's own frame.
    - ``reward``: weights of named terms, default ``{"goal": 1.0}``.
    - ``frame_skip``: camera ticks per step (default 1).
    - ``end_on_goal`` (default True): terminate at a goal; else at the match's end.
    - ``max_episode_s``: truncate after this much simulated time (default None: never).
    - ``render_mode``: ``rgb_array`` or ``human`` (only where a display exists);
      ``render_width_px``: the frame's width (default 640).

    ``pickle`` and ``copy.deepcopy`` give an env in the same state (:mod:`.copying`).
    """

    #: Gymnasium's class-level convention; each env sets its own copy with its frame rate.
    metadata: dict[str, Any] = {"render_modes": render_modes(), "render_fps": 60}  # noqa: RUF012

    def __init__(
        self,
        scenario: Scenario | str | Path | None = None,
        *,
        team: str = "home",
        opponent: str | None = None,
        action: str = "wheels",
        observation: str = "estimate",
        reward: Mapping[str, float] | None = None,
        frame_skip: int = 1,
        end_on_goal: bool = True,
        max_episode_s: float | None = None,
        render_mode: str | None = None,
        render_width_px: int = 640,
    ) -> None:
        kwargs = {k: v for k, v in locals().items() if k not in ("self", "scenario", "__class__")}
        self._init_args = (scenario, kwargs)
        if team not in TEAMS:
            raise ValueError(f"team must be one of {', '.join(TEAMS)}; got {team!r}")
        opts = options(action, observation, reward, frame_skip, end_on_goal, max_episode_s)
        render_width_px = check_render_width(render_width_px)
        self.team = team
        self.session = session = Session(
            resolve_scenario(scenario, opponent, (team,)), (team,), opts
        )
        if not session.team_robots[team]:
            raise ValueError(f"the scenario has no {team} robots to act")
        self.layout = session.layout(team)
        self.robots = tuple(session.team_robots[team])
        codec = session.codecs[team]
        self.action_space = ActionBox(-1.0, 1.0, (codec.size,), np.float32)
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (self.layout.size,), np.float32)
        self.observation_labels = obs_layout.labels(session.robot_ids, self.layout.rows.tolist())
        self.render_mode = check_render_mode(render_mode)
        rate = session.config.physics.camera_rate_hz
        self.metadata = {**type(self).metadata, "render_fps": rate / opts.frame_skip}
        self._frames = (
            FrameRenderer(session, render_mode, render_width_px, self.metadata["render_fps"])
            if render_mode
            else None
        )

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        match_seed = int(self.np_random.integers(MATCH_SEEDS))
        self.session.reset(match_seed)
        self._episode = (match_seed, [])
        if self.render_mode == "human":
            self.render()
        return self.session.observe(self.layout, self.team), self.session.info(self.team)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        session = self.session
        out = session.step(session.codecs[self.team].decode(action))
        reward = session.rewards[self.team].reward()
        if self._episode is not None:  # for a copy (:mod:`.copying`)
            self._episode[1].append(np.array(action, copy=True))
        if self.render_mode == "human":
            self.render()
        obs = session.observe(self.layout, self.team)
        return obs, reward, out.terminated, out.truncated, session.info(self.team)

    def _replay(self, seed: int, actions: list[Any]) -> None:
        session, codec = self.session, self.session.codecs[self.team]
        session.reset(seed)
        for action in actions:
            session.step(codec.decode(action))
            session.rewards[self.team].reward()
        self._episode = (seed, list(actions))

    def _copy_extra(self) -> Any:
        return (self._np_random, self._np_random_seed)

    def _restore(self, extra: Any) -> None:
        self._np_random, self._np_random_seed = extra

    def render(self) -> np.ndarray | None:
        if self._frames is None:
            return None
        return self._frames.render()

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close()
