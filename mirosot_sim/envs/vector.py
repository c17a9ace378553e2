"""``MiroSot-v0`` as a native Gymnasium vector env: B matches in one process, one
:class:`~mirosot_sim.match.batch.MatchBatch`, the observation and reward computed once over the
batch (:mod:`~mirosot_sim.envs.batched`).

``gymnasium.make_vec("mirosot_sim.envs:MiroSot-v0", num_envs=B,
vectorization_mode="vector_entry_point", **options)`` makes one, with the options of
``MiroSot-v0`` (:class:`~mirosot_sim.envs.gym_env.MiroSotEnv`) and:

- autoreset ``SAME_STEP`` (``metadata["autoreset_mode"]``): a step that ends a sub-env's
  episode returns the first observation of its next episode, with the last one in
  ``info["final_obs"][i]`` and that step's info in ``info["final_info"]`` (masks
  ``info["_final_obs"]``, ``info["_final_info"]``), exactly as Gymnasium's ``SyncVectorEnv``
  in that mode;
- seeds as Gymnasium's vector envs take them: ``reset(seed=s)`` seeds sub-env i with ``s + i``,
  a list seeds each, None draws; sub-env i then plays, episode after episode, what a single
  ``MiroSot-v0`` reset with that seed plays (the tests check it bit for bit);
- ``opponent="agent"``: self-play; sub-envs 2i and 2i+1 are match i's home and away team, each
  observing and acting in its own frame, so one policy plays both sides (``num_envs`` even;
  match i is seeded by sub-env 2i's seed);
- ``render_mode="rgb_array"``: ``render()`` tiles the matches' frames, row by row, into one
  image (``ceil(sqrt(B))`` columns).

A step decodes every sub-env's action first (the single env's checks, a ``ValueError`` naming
the sub-env), then plays ``frame_skip`` camera ticks of the batch; a match whose episode ends at
a tick is not stepped further in that step.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from mirosot_sim.envs import layout as obs_layout
from mirosot_sim.envs.actions import ActionCodec
from mirosot_sim.envs.batched import FieldStateBatch, RewardBatch, observe
from mirosot_sim.envs.gym_env import MATCH_SEEDS
from mirosot_sim.envs.rendering import check_render_mode
from mirosot_sim.envs.rewards import TERMS
from mirosot_sim.envs.session import (
    PLACEMENTS,
    TEAMS,
    check_render_width,
    options,
    resolve_scenario,
)
from mirosot_sim.envs.spaces import ActionBox
from mirosot_sim.match.batch import MatchBatch
from mirosot_sim.match.events import Event, EventKind
from mirosot_sim.match.loop import Match, Step
from mirosot_sim.match.scenario import Scenario
from mirosot_sim.physics.snapshot import Snapshot
from mirosot_sim.strategy.commands import Command
from mirosot_sim.teams import AWAY, HOME, team_of
from mirosot_sim.vision import Estimate

#: ``opponent`` for self-play: both teams' actions come from the agent.
SELF_PLAY = "agent"
BoolArray = npt.NDArray[np.bool_]


class MiroSotVectorEnv(gym.vector.VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """``num_envs`` sub-envs of ``MiroSot-v0`` in one process (module doc)."""

    metadata: dict[str, Any] = {  # noqa: RUF012 - Gymnasium's class-level convention
        "render_modes": ["rgb_array"],
        "render_fps": 60,
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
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
        if not _whole(num_envs) or num_envs < 1:
            raise ValueError(f"num_envs must be a whole number >= 1, got {num_envs!r}")
        if team not in TEAMS:
            raise ValueError(f"team must be one of {', '.join(TEAMS)}; got {team!r}")
        self_play = opponent == SELF_PLAY
        if self_play and num_envs % 2:
            raise ValueError(
                f"num_envs must be even with opponent={SELF_PLAY!r} (sub-envs 2i and 2i+1 are "
                f"match i's home and away team), got {num_envs}"
            )
        self.opts = opts = options(
            action, observation, reward, frame_skip, end_on_goal, max_episode_s
        )
        render_width_px = check_render_width(render_width_px)
        if render_mode is not None and render_mode != "rgb_array":
            check_render_mode(render_mode)  # an unknown mode's error first
            raise ValueError(f"render_mode must be rgb_array for a vector env; got {render_mode!r}")
        self.teams: tuple[str, ...] = TEAMS if self_play else (team,)
        self.scenario = resolve_scenario(scenario, None if self_play else opponent, self.teams)
        cfg = self.config = self.scenario.config
        self.num_envs = int(num_envs)
        self.size = size = self.num_envs // len(self.teams)  # matches
        self.robot_ids = robot_ids = self.scenario.robot_ids
        team_robots = {t: [r for r in robot_ids if team_of(r) == t] for t in TEAMS}
        for t in self.teams:
            if not team_robots[t]:
                raise ValueError(f"the scenario has no {t} robots to act")
        if self_play and len(team_robots[HOME]) != len(team_robots[AWAY]):
            raise ValueError(
                f"opponent={SELF_PLAY!r} needs as many robots a side (one policy plays both), "
                f"got {len(team_robots[HOME])} home and {len(team_robots[AWAY])} away"
            )
        self.team = self.teams[0]
        self.layouts = {t: obs_layout.layout(cfg, robot_ids, t) for t in self.teams}
        self.codecs = [
            {t: ActionCodec(opts.action, cfg, team_robots[t]) for t in self.teams}
            for _ in range(size)
        ]
        self.rewards = {t: RewardBatch(t, cfg, robot_ids, opts.weights, size) for t in self.teams}
        codec = self.codecs[0][self.team] if size else ActionCodec(opts.action, cfg, [])
        self.single_action_space = ActionBox(-1.0, 1.0, (codec.size,), np.float32)
        lay = self.layouts[self.team]
        self.single_observation_space = gym.spaces.Box(-1.0, 1.0, (lay.size,), np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.observation_labels = obs_layout.labels(robot_ids, lay.rows.tolist())
        self.render_mode = render_mode
        self._render_width_px = render_width_px
        self._renderer: Any = None
        rate = cfg.physics.camera_rate_hz
        self.metadata = {**type(self).metadata, "render_fps": rate / opts.frame_skip}
        self.tick_s = 1.0 / rate
        # sub-env j is match _match_of[j]'s team _team_of[j]
        self._match_of = np.arange(self.num_envs) // len(self.teams)
        self._team_rows = {t: slice(k, None, len(self.teams)) for k, t in enumerate(self.teams)}
        self.batch: MatchBatch | None = None
        self.state = FieldStateBatch(size, len(robot_ids))
        self.frame_is_home = {t: np.ones(size, dtype=bool) for t in TEAMS}
        self._rngs: list[np.random.Generator | None] = [None] * size
        self._rng_seeds: list[int | None] = [None] * size
        self._events: list[list[Event]] = [[] for _ in range(size)]
        self._obs = np.zeros((self.num_envs, lay.size), dtype=np.float32)
        self._needs_truth = any(r.needs_truth for r in self.rewards.values())

    # --- seeds --------------------------------------------------------------------------------
    @property
    def np_random_seed(self) -> tuple[int | None, ...]:
        """Each match's generator's seed (as a single env's ``np_random_seed``)."""
        return tuple(self._rng_seeds)

    def _seed_matches(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        """Each match's seed from ``reset``'s (sub-env seeds; a match takes its first sub-env's)."""
        if seed is None:
            seeds: list[Any] = [None] * self.num_envs
        elif _whole(seed):
            seeds = [int(seed) + i for i in range(self.num_envs)]  # type: ignore[call-overload]
        elif isinstance(seed, Sequence) and not isinstance(seed, str | bytes):
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(
                    f"seed: a list of seeds must have num_envs={self.num_envs} entries, "
                    f"got {len(seeds)}"
                )
        else:
            raise ValueError(f"seed must be None, a whole number or a list of them, got {seed!r}")
        for i, s in enumerate(seeds):
            if s is not None and not (_whole(s) and s >= 0):
                raise ValueError(f"seed of sub-env {i} must be a whole number >= 0, got {s!r}")
        return [None if s is None else int(s) for s in seeds[:: len(self.teams)]]

    def _draw_seed(self, b: int) -> int:
        rng = self._rngs[b]
        if rng is None:
            rng, self._rng_seeds[b] = seeding.np_random()
            self._rngs[b] = rng
        return int(rng.integers(MATCH_SEEDS))

    # --- reset --------------------------------------------------------------------------------
    def reset(
        self,
        *,
        seed: int | list[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every match (or those of ``options["reset_mask"]``, a (num_envs,) bool array as
        ``SyncVectorEnv`` takes it; both sub-envs of a self-play match together)."""
        match_seeds = self._seed_matches(seed)
        reset = np.ones(self.size, dtype=bool)
        if options is not None and "reset_mask" in options:
            reset = self._reset_mask(options["reset_mask"])
        for b, s in enumerate(match_seeds):
            if s is not None and reset[b]:
                self._rngs[b], self._rng_seeds[b] = seeding.np_random(s)
        if self.batch is None:
            reset[:] = True  # the first reset starts every match
        rows = np.flatnonzero(reset)
        self._reset_matches(rows)
        self._observe(rows)
        return self._obs.copy(), self._infos(rows)

    def _reset_mask(self, mask: Any) -> BoolArray:
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
            raise TypeError("options['reset_mask'] must be a numpy bool array")
        if mask.shape != (self.num_envs,):
            raise ValueError(
                f"options['reset_mask'] must have shape ({self.num_envs},), got {mask.shape}"
            )
        if not mask.any():
            raise ValueError("options['reset_mask'] must reset at least one sub-env")
        pairs = mask.reshape(self.size, len(self.teams))
        if not (pairs == pairs[:, :1]).all():
            raise ValueError(
                "options['reset_mask']: sub-envs 2i and 2i+1 are one match (self-play): reset "
                "both or neither"
            )
        return np.asarray(pairs[:, 0])

    def _reset_matches(self, rows: npt.NDArray[np.intp]) -> None:
        """Start matches ``rows`` again, each with the next seed of its generator (the first
        reset makes the batch: every match)."""
        if self.batch is None:
            rows = np.arange(self.size)
            seeds = [self._draw_seed(b) for b in range(self.size)]
            self.batch = MatchBatch(
                self.scenario, self.size, seeds=seeds, external_teams=self.teams
            )
            for b, match in enumerate(self.batch.matches):
                self._events[b] = list(match.events)
        else:
            for b in rows.tolist():
                self._events[b] = list(self.batch.reset(b, self._draw_seed(b)).events)
        for b in rows.tolist():
            for codec in self.codecs[b].values():
                codec.reset()
        self._frames(rows)
        matches = self.batch.matches
        for t, reward in self.rewards.items():
            reward.begin_step(rows)
            if reward.needs_truth:
                ball, pose, _ = _truth([matches[b].snapshot for b in rows.tolist()])
                reward.start(rows, ball, pose, self.frame_is_home[t][rows])
        self._read(rows)

    # --- step ---------------------------------------------------------------------------------
    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        batch = self.batch
        if batch is None:
            raise RuntimeError("call reset() before step()")
        given = self._decode(actions)
        opts, size, teams = self.opts, self.size, self.teams
        for reward in self.rewards.values():
            reward.begin_step()
        terminated = np.zeros(size, dtype=bool)
        truncated = np.zeros(size, dtype=bool)
        active = np.ones(size, dtype=bool)
        events: list[list[Event]] = [[] for _ in range(size)]
        limit = opts.max_episode_s
        cut = None if limit is None else limit - 0.5 * self.tick_s
        for tick in range(opts.frame_skip):
            commands = [
                self._commands(b, given[b] if tick == 0 else None) if active[b] else None
                for b in range(size)
            ]
            steps = batch.step(commands, active.tolist())
            rows = np.flatnonzero(active)
            placed = np.zeros(len(rows), dtype=bool)
            ticked_any = []
            for k, b in enumerate(rows.tolist()):
                step = steps[b]
                assert step is not None
                ticked = step.events
                goal = False
                if ticked:  # usually none
                    placed[k] = any(e.kind in PLACEMENTS for e in ticked)
                    goal = opts.end_on_goal and any(e.kind == EventKind.GOAL for e in ticked)
                    events[b].extend(ticked)
                    ticked_any.append(b)
                    if placed[k]:
                        for codec in self.codecs[b].values():
                            codec.reset(forget=False)
                    for reward in self.rewards.values():
                        reward.events(b, ticked)
                if step.done or goal:
                    terminated[b] = True
                    active[b] = False
                elif cut is not None and step.t_s >= cut:
                    truncated[b] = True
                    active[b] = False
            if ticked_any:
                self._frames(np.array(ticked_any, dtype=np.intp))
            if self._needs_truth:
                ball, pose, wheels = _truth([steps[b].snapshot for b in rows.tolist()])  # type: ignore[union-attr]
                for t, reward in self.rewards.items():
                    if reward.needs_truth:
                        frames = self.frame_is_home[t][rows]
                        reward.tick(rows, ball, pose, wheels, placed, frames)
            if not active.any():
                break
        self._events = events
        every = np.arange(size)
        self._read(every)
        self._observe(every)
        rewards = np.zeros(self.num_envs)
        for t, reward in self.rewards.items():
            rewards[self._team_rows[t]] = reward.reward()
        infos = self._infos(every)
        done = terminated | truncated
        sub_terminated = np.repeat(terminated, len(teams))
        sub_truncated = np.repeat(truncated, len(teams))
        if done.any():
            ended = np.flatnonzero(done)
            final: dict[str, Any] = {}
            for j in np.flatnonzero(np.repeat(done, len(teams))).tolist():
                final = self._add_info(
                    final,
                    {"final_obs": self._obs[j].copy(), "final_info": self._info(j)},
                    j,
                )
            self._reset_matches(ended)
            self._observe(ended)
            infos = self._infos(every)
            infos.update(final)
        return self._obs.copy(), rewards, sub_terminated, sub_truncated, infos

    def _decode(self, actions: Any) -> list[dict[str, Command]]:
        """Every sub-env's commands, by match (the single env's checks, naming the sub-env)."""
        given = np.asarray(actions) if not isinstance(actions, np.ndarray) else actions
        n = self.num_envs
        if given.ndim == 0 or given.shape[0] != n:
            raise ValueError(
                f"actions must have one row per sub-env: shape ({n}, "
                f"{self.single_action_space.shape[0]}), got shape {given.shape}"
            )
        out: list[dict[str, Command]] = [{} for _ in range(self.size)]
        teams = self.teams
        for j in range(n):
            b, t = divmod(j, len(teams))
            try:
                out[b].update(self.codecs[b][teams[t]].decode(given[j]))
            except ValueError as exc:
                raise ValueError(f"sub-env {j} (match {b}, {teams[t]}): {exc}") from None
        return out

    def _commands(
        self, b: int, given: Mapping[str, Command] | None
    ) -> Mapping[str, Command] | None:
        """A tick's commands in match ``b``: the ones given, and every kept ``velocity`` target
        shaped again (as the single env's)."""
        held: dict[str, Command] = {}
        for codec in self.codecs[b].values():
            held.update(codec.hold(given))
        if not held:
            return given
        if given:
            held.update(given)
        return held

    def _frames(self, rows: npt.NDArray[np.intp]) -> None:
        assert self.batch is not None
        matches = self.batch.matches
        for team in TEAMS:
            frames = self.frame_is_home[team]
            for b in rows.tolist():
                frames[b] = matches[b].frame_of(team) == HOME

    def _read(self, rows: npt.NDArray[np.intp]) -> None:
        """The state rows ``rows`` of the next observations are cut from (estimate or truth)."""
        assert self.batch is not None
        matches = self.batch.matches
        sources: list[Estimate] | list[Snapshot]
        if self.opts.observation == "estimate":
            sources = [matches[b].estimate for b in rows.tolist()]
            rotated = np.array([s.frame != HOME for s in sources], dtype=bool)
        else:
            sources = [matches[b].snapshot for b in rows.tolist()]
            rotated = None
        if not sources:
            return
        self.state.fill(
            rows,
            np.stack([s.ball_position for s in sources]),
            np.stack([s.ball_velocity for s in sources]),
            np.stack([s.robot_pose for s in sources]),
            np.stack([s.robot_velocity for s in sources]),
            rotated,
        )

    def _observe(self, rows: npt.NDArray[np.intp]) -> None:
        if not len(rows):
            return
        n_teams = len(self.teams)
        for k, t in enumerate(self.teams):
            self._obs[rows * n_teams + k] = observe(
                self.state, self.layouts[t], self.frame_is_home[t][rows], rows
            )

    # --- info ---------------------------------------------------------------------------------
    def _info(self, j: int) -> dict[str, Any]:
        """Sub-env ``j``'s info as the single env gives it (score, events, restart, t_s, its
        team's reward terms)."""
        assert self.batch is not None
        b, t = divmod(j, len(self.teams))
        match = self.batch.matches[b]
        events = self._events[b]
        return {
            "score": match.referee.score,
            "events": [e.to_dict() for e in events] if events else [],
            "restart": _restart(events),
            "t_s": match.world.time_s,
            "reward_terms": dict(
                zip(TERMS, self.rewards[self.teams[t]].terms[:, b].tolist(), strict=True)
            ),
        }

    def _infos(self, rows: npt.NDArray[np.intp]) -> dict[str, Any]:
        """The batched info of the sub-envs of matches ``rows``, as Gymnasium's vector envs
        batch the single env's (arrays over the sub-envs, a ``_key`` mask beside each key)."""
        assert self.batch is not None
        n, teams, matches = self.num_envs, self.teams, self.batch.matches
        n_teams = len(teams)
        subs = (rows[:, None] * n_teams + np.arange(n_teams)).ravel()
        mask = np.zeros(n, dtype=bool)
        mask[subs] = True
        per_sub = np.repeat(rows, n_teams)
        score: dict[str, Any] = {}
        for side in TEAMS:
            goals = np.zeros(n, dtype=np.int64)
            goals[subs] = [matches[b].referee.goals(side) for b in per_sub.tolist()]
            score[side], score[f"_{side}"] = goals, mask.copy()
        events = np.full(n, None, dtype=object)
        restart = np.full(n, None, dtype=object)
        t_s = np.zeros(n)
        for j, b in zip(subs.tolist(), per_sub.tolist(), strict=True):
            ev = self._events[b]
            events[j] = [e.to_dict() for e in ev] if ev else []
            restart[j] = _restart(ev)
            t_s[j] = matches[b].world.time_s
        terms: dict[str, Any] = {}
        for k, name in enumerate(TERMS):
            values = np.zeros(n)
            for i, t in enumerate(teams):
                values[rows * n_teams + i] = self.rewards[t].terms[k, rows]
            terms[name], terms[f"_{name}"] = values, mask.copy()
        return {
            "score": score,
            "_score": mask.copy(),
            "events": events,
            "_events": mask.copy(),
            "restart": restart,
            "_restart": mask.copy(),
            "t_s": t_s,
            "_t_s": mask.copy(),
            "reward_terms": terms,
            "_reward_terms": mask.copy(),
        }

    # --- frames -------------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """The matches' frames tiled row by row (``ceil(sqrt(B))`` columns, black where none)."""
        if self.render_mode is None:
            return None
        if self.batch is None:
            raise RuntimeError("call reset() before render()")
        from mirosot_sim.render import Renderer, RenderOptions
        from mirosot_sim.render.recorder import hud_of

        if self._renderer is None:
            self._renderer = Renderer.from_config(
                self.config, RenderOptions(width_px=self._render_width_px)
            )
        r = self._renderer
        frames = []
        for match in self.batch.matches:
            snap = match.snapshot
            frames.append(r.rgb(r.draw(snap, overlays=match.overlays(), hud=hud_of(match, snap))))
        return tile(frames)

    @property
    def matches(self) -> list[Match]:
        """Each match of the batch (reset first)."""
        if self.batch is None:
            raise RuntimeError("call reset() first")
        return self.batch.matches


def tile(frames: Sequence[npt.NDArray[np.uint8]]) -> npt.NDArray[np.uint8]:
    """(H, W, 3) frames side by side, ``ceil(sqrt(len))`` a row, black where a row is short."""
    h, w, c = frames[0].shape
    cols = math.ceil(math.sqrt(len(frames)))
    rows = math.ceil(len(frames) / cols)
    out = np.zeros((rows * h, cols * w, c), dtype=np.uint8)
    for k, frame in enumerate(frames):
        r, q = divmod(k, cols)
        out[r * h : (r + 1) * h, q * w : (q + 1) * w] = frame
    return out


def _truth(snaps: Sequence[Snapshot]) -> tuple[Any, Any, Any]:
    """The (k, 2) ball positions, (k, N, 3) robot poses and (k, N, 2) wheel speeds."""
    return (
        np.stack([s.ball_position for s in snaps]),
        np.stack([s.robot_pose for s in snaps]),
        np.stack([s.wheel_speed for s in snaps]),
    )


def _restart(events: Sequence[Event]) -> str | None:
    if not events:
        return None
    return next((str(e.kind) for e in reversed(events) if e.kind in PLACEMENTS), None)


def _whole(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)
