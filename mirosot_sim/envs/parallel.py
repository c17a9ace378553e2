"""The PettingZoo form: every robot of the chosen teams is an agent (``parallel_env``), and the AEC
form by PettingZoo's own conversion (``env``).

Agents are robot ids (``home1`` ... ``away3``). Each observes in its own team's frame with itself
first (:mod:`~mirosot_sim.envs.layout`), acts with one robot's block of the action level
(:mod:`~mirosot_sim.envs.actions`) and gets its team's reward (:mod:`~mirosot_sim.envs.rewards`).
Both teams by default, which is self-play through one env; ``teams=("home",)`` lets the away team
play its scenario strategy or ``opponent``. An agent left out of a step's actions keeps its last
command. Every agent's episode ends at the same step (a goal with ``end_on_goal``, the match's
end, ``max_episode_s``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from pettingzoo.utils import parallel_to_aec
from pettingzoo.utils.env import AECEnv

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
from mirosot_sim.match.arguments import check_seed
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.strategy.commands import Command
from mirosot_sim.teams import team_of

MATCH_SEEDS = 2**31 - 1


class MiroSotParallelEnv(ReplayCopy, ParallelEnv[str, np.ndarray, np.ndarray]):  # type: ignore[misc]
    """The robots of ``teams`` as agents; the other options as for ``MiroSot-v0``; ``pickle``
    and ``copy.deepcopy`` give an env in the same state (:mod:`.copying`)."""

    #: PettingZoo's class-level convention; each env sets its own copy with its frame rate.
    metadata: dict[str, Any] = {  # noqa: RUF012
        "name": "mirosot_v0",
        "render_modes": render_modes(),
        "render_fps": 60,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: Scenario | str | Path | None = None,
        *,
        teams: Sequence[str] = TEAMS,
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
        teams = tuple(teams)
        if any(t not in TEAMS for t in teams) or (not teams and render_mode is None):
            raise ValueError(
                f"teams must be some of {', '.join(TEAMS)} (none only to watch it with a "
                f"render_mode); got {teams!r}"
            )
        opts = options(action, observation, reward, frame_skip, end_on_goal, max_episode_s)
        render_width_px = check_render_width(render_width_px)
        self.session = session = Session(resolve_scenario(scenario, opponent, teams), teams, opts)
        self.possible_agents = [r for r in session.robot_ids if team_of(r) in session.external]
        if teams and not self.possible_agents:
            raise ValueError(f"the scenario has no robots of {', '.join(teams)} to act")
        self.agents: list[str] = []
        self._team = {rid: team_of(rid) for rid in self.possible_agents}
        self._layouts = {rid: session.layout(self._team[rid], rid) for rid in self.possible_agents}
        self._action_spaces = {
            rid: ActionBox(-1.0, 1.0, (session.codecs[self._team[rid]].block,), np.float32)
            for rid in self.possible_agents
        }
        self._observation_spaces = {
            rid: spaces.Box(-1.0, 1.0, (lay.size,), np.float32)
            for rid, lay in self._layouts.items()
        }
        self.observation_spaces = self._observation_spaces
        self.action_spaces = self._action_spaces
        self.render_mode = check_render_mode(render_mode)
        rate = session.config.physics.camera_rate_hz
        self.metadata = {**type(self).metadata, "render_fps": rate / opts.frame_skip}
        self._frames = (
            FrameRenderer(session, render_mode, render_width_px, self.metadata["render_fps"])
            if render_mode
            else None
        )
        self._rng: np.random.Generator | None = None

    @property
    def over(self) -> bool:
        """Whether the episode is over (with no agents, ``teams=()``, the only way to tell)."""
        return bool(self.session.over)

    # the same space object every call (PettingZoo's API test checks it)
    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(None if seed is None else check_seed(seed))
        match_seed = int(self._rng.integers(MATCH_SEEDS))
        self.session.reset(match_seed)
        self._episode = (match_seed, [])
        self.agents = list(self.possible_agents)
        if self.render_mode == "human":
            self.render()
        return self._observations(), self._infos()

    def step(
        self, actions: Mapping[str, Any]
    ) -> tuple[
        dict[str, np.ndarray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        session = self.session
        commands: dict[str, Command] = {}
        for rid, a in actions.items():
            if rid not in self._team:
                raise KeyError(f"{rid!r} is not an agent of this env ({', '.join(self.agents)})")
            commands.update(session.codecs[self._team[rid]].decode(a, (rid,)))
        out = session.step(commands)
        team_reward = {t: r.reward() for t, r in session.rewards.items()}
        if self._episode is not None:  # for a copy (:mod:`.copying`)
            self._episode[1].append({rid: np.array(a, copy=True) for rid, a in actions.items()})
        agents = self.agents
        rewards = {rid: team_reward[self._team[rid]] for rid in agents}
        terminated = dict.fromkeys(agents, out.terminated)
        truncated = dict.fromkeys(agents, out.truncated)
        obs, infos = self._observations(), self._infos()
        if out.terminated or out.truncated:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return obs, rewards, terminated, truncated, infos

    def _replay(self, seed: int, actions: list[Any]) -> None:
        self.session.reset(seed)
        self._episode = (seed, [])
        self.agents = list(self.possible_agents)
        for given in actions:
            self.step(given)

    def _copy_extra(self) -> Any:
        return (self._rng, list(self.agents))

    def _restore(self, extra: Any) -> None:
        self._rng, self.agents = extra[0], list(extra[1])

    def _observations(self) -> dict[str, np.ndarray]:
        session, team = self.session, self._team
        return {rid: session.observe(self._layouts[rid], team[rid]) for rid in self.agents}

    def _infos(self) -> dict[str, dict[str, Any]]:
        by_team = {t: self.session.info(t) for t in self.session.external}
        return {rid: dict(by_team[self._team[rid]]) for rid in self.agents}

    def render(self) -> np.ndarray | None:
        if self._frames is None:
            return None
        return self._frames.render()

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close()

    def state(self) -> np.ndarray:
        """The whole field (truth or estimate, per ``observation``) in the home team's frame."""
        session = self.session
        lay = session.layout(TEAMS[0])
        return lay.observe(session.state, True)


def parallel_env(
    scenario: Scenario | str | Path | None = None, **kwargs: Any
) -> MiroSotParallelEnv:
    """``MiroSotParallelEnv(scenario, **kwargs)``: the robots of the chosen teams as agents."""
    return MiroSotParallelEnv(scenario, **kwargs)


def env(
    scenario: Scenario | str | Path | None = None, **kwargs: Any
) -> AECEnv[str, np.ndarray, np.ndarray]:
    """The AEC form of :func:`parallel_env` (PettingZoo's ``parallel_to_aec``)."""
    return parallel_to_aec(MiroSotParallelEnv(scenario, **kwargs))
