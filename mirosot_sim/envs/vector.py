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
import operator
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn

import gymnasium as gym
import numpy as np
import numpy.typing as npt
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from mirosot_sim.envs import layout as obs_layout
from mirosot_sim.envs.actions import ActionCodec
from mirosot_sim.envs.batched import ALL, FieldStateBatch, LayoutBatch, RewardBatch
from mirosot_sim.envs.gym_env import MATCH_SEEDS
from mirosot_sim.envs.rendering import check_render_mode
from mirosot_sim.envs.rewards import TERMS
from mirosot_sim.envs.session import (
    PLACEMENTS,
    TEAMS,
    check_render_width,
    options,
    resolve_scenario,
    restart_of,
    tick_commands,
    whole_number,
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

_FLOATS = (np.dtype(np.float32), np.dtype(np.float64))
#: From this many sub-envs a ``wheels`` batch is decoded in one pass (fewer: row by row, which
#: costs less there; both give the same commands, a test pins it).
_WHOLE_BATCH_DECODE = 8
#: ``opponent`` for self-play: both teams' actions come from the agent.
SELF_PLAY = "agent"
BoolArray = npt.NDArray[np.bool_]
_ROTATED = np.ones(1, dtype=np.bool_)  # a batch of one in the away frame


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
        if not whole_number(num_envs) or num_envs < 1:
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
        team_robots: dict[str, list[str]] = {
            str(t): [r for r in robot_ids if team_of(r) == t] for t in TEAMS
        }
        for t in self.teams:
            if not team_robots[t]:
                raise ValueError(f"the scenario has no {t} robots to act")
        if self_play and len(team_robots[HOME]) != len(team_robots[AWAY]):
            raise ValueError(
                f"opponent={SELF_PLAY!r} needs as many robots a side (one policy plays both), "
                f"got {len(team_robots[HOME])} home and {len(team_robots[AWAY])} away"
            )
        self.team = self.teams[0]
        self.layouts = {t: LayoutBatch(obs_layout.layout(cfg, robot_ids, t)) for t in self.teams}
        self.codecs = [
            {t: ActionCodec(opts.action, cfg, team_robots[t]) for t in self.teams}
            for _ in range(size)
        ]
        self.rewards = {t: RewardBatch(t, cfg, robot_ids, opts.weights, size) for t in self.teams}
        codec = self.codecs[0][self.team] if size else ActionCodec(opts.action, cfg, [])
        self._action_size = codec.size
        self.single_action_space = ActionBox(-1.0, 1.0, (codec.size,), np.float32)
        lay = self.layouts[self.team]
        self.single_observation_space = gym.spaces.Box(-1.0, 1.0, (lay.size,), np.float32)
        # the batched Box (batch_space's bounds), sampled as cheaply as the single env's
        self.action_space = ActionBox(-1.0, 1.0, (self.num_envs, codec.size), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.observation_labels = obs_layout.labels(robot_ids, lay.layout.rows.tolist())
        self.render_mode = render_mode
        self._render_width_px = render_width_px
        self._renderer: Any = None
        rate = cfg.physics.camera_rate_hz
        self.metadata = {**type(self).metadata, "render_fps": rate / opts.frame_skip}
        self.tick_s = 1.0 / rate
        self._team_rows = {t: slice(k, None, len(self.teams)) for k, t in enumerate(self.teams)}
        self.batch: MatchBatch | None = None
        self.state = FieldStateBatch(size, len(robot_ids))
        self.frame_is_home: dict[str, BoolArray] = {
            str(t): np.ones(size, dtype=bool) for t in TEAMS
        }
        self._rngs: list[np.random.Generator | None] = [None] * size
        self._rng_seeds: list[int | None] = [None] * size
        self._events: list[list[Event]] = [[] for _ in range(size)]
        self._goals = np.zeros((size, len(TEAMS)), dtype=np.int64)  # the score, home and away
        self._obs = np.zeros((self.num_envs, lay.size), dtype=np.float32)
        self._needs_truth = any(r.needs_truth for r in self.rewards.values())
        self._every = np.arange(size)  # the rows of every match
        self._term_keys = tuple((name, f"_{name}") for name in TERMS)
        # the info's masks when every sub-env has the key: one read-only array, shared
        self._every_sub_env = np.ones(self.num_envs, dtype=bool)
        self._every_sub_env.flags.writeable = False

    # --- seeds --------------------------------------------------------------------------------
    @property
    def np_random_seeds(self) -> tuple[int | None, ...]:
        """Each match's generator's seed (as a single env's ``np_random_seed``)."""
        return tuple(self._rng_seeds)

    def _seed_matches(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        """Each match's seed from ``reset``'s (sub-env seeds; a match takes its first sub-env's)."""
        if seed is None:
            seeds: list[Any] = [None] * self.num_envs
        elif whole_number(seed):
            start = operator.index(seed)  # type: ignore[arg-type]
            seeds = [start + i for i in range(self.num_envs)]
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
            if s is not None and not (whole_number(s) and s >= 0):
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
        if len(rows) == self.size:
            self._obs = self._observations(ALL)
        else:  # the other sub-envs keep theirs (a fresh array: the last one was handed out)
            self._obs = self._obs.copy()
            self._observations(rows, self._obs)
        return self._obs, self._infos(rows)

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
        self._score(rows)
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
        if self.batch is None:
            raise RuntimeError("call reset() before step()")
        given = self._decode(actions)  # every sub-env's checks before any physics
        terminated, truncated, any_ended = self._play(given)
        self._read(ALL)
        self._obs = self._observations(ALL)
        n_teams = len(self.teams)
        if n_teams == 1:
            rewards = self.rewards[self.team].reward()  # a fresh (B,) array
        else:
            rewards = np.zeros(self.num_envs)
            for t, reward in self.rewards.items():
                rewards[self._team_rows[t]] = reward.reward()
        final: dict[str, Any] = {}
        if any_ended:  # SAME_STEP: the last observation and info, then the next episode
            done = terminated | truncated
            for j in np.flatnonzero(np.repeat(done, n_teams)).tolist():
                last = {"final_obs": self._obs[j].copy(), "final_info": self._info(j)}
                final = self._add_info(final, last, j)
            ended = np.flatnonzero(done)
            self._reset_matches(ended)
            self._observations(ended, self._obs)
        infos = self._infos(ALL)
        infos.update(final)
        return (
            self._obs,
            rewards,
            terminated if n_teams == 1 else np.repeat(terminated, n_teams),
            truncated if n_teams == 1 else np.repeat(truncated, n_teams),
            infos,
        )

    def _play(self, given: list[dict[str, Command]]) -> tuple[BoolArray, BoolArray, bool]:
        """``frame_skip`` ticks of the batch, the commands given at the first; a match whose
        episode ends is not stepped further. Returns which terminated, which truncated and
        whether any episode ended."""
        batch = self.batch
        assert batch is not None
        size, frame_skip = self.size, self.opts.frame_skip
        for reward in self.rewards.values():
            reward.begin_step()
        terminated = np.zeros(size, dtype=bool)
        truncated = np.zeros(size, dtype=bool)
        active = self._every_sub_env[:: len(self.teams)].copy()  # every match playing
        self._events = [[] for _ in range(size)]
        held = self.opts.action == "velocity"  # its targets are shaped again every tick
        every = True  # every match still playing
        for tick in range(frame_skip):
            commands: list[Mapping[str, Command] | None]
            if not held:  # the given commands stand (they are not shaped again)
                commands = list(given) if tick == 0 else [None] * size
            else:
                commands = [
                    self._commands(b, given[b] if tick == 0 else None) if active[b] else None
                    for b in range(size)
                ]
            if every:
                rows, playing = self._every, None
            else:
                rows, playing = np.flatnonzero(active), active.tolist()
            steps = batch.step(commands, playing)
            placed, ended = self._outcomes(steps, rows, active, terminated, truncated)
            if ended:
                self._raise_failure(rows)
            every = every and not ended
            if self._needs_truth:
                ball, pose, wheels = _truth([steps[b] for b in rows.tolist()])
                for t, reward in self.rewards.items():
                    if reward.needs_truth:
                        frames = self.frame_is_home[t][rows]
                        reward.tick(rows, ball, pose, wheels, placed, frames)
            if ended and not active.any():
                break
        return terminated, truncated, not every

    def _raise_failure(self, rows: npt.NDArray[np.intp]) -> None:
        """A strategy that failed in one of the matches ``rows`` (an opponent's ``decide``
        raised or broke a rule) ends the step as it ends a single env's: its
        :class:`~mirosot_sim.strategy.faults.StrategyError`, with a note naming the match."""
        assert self.batch is not None
        for b in rows.tolist():
            failure = self.batch.matches[b].failure
            if failure is not None:
                failure.add_note(f"in match {b} of the vector env")
                raise failure

    def _outcomes(
        self,
        steps: Sequence[Step | None],
        rows: npt.NDArray[np.intp],
        active: BoolArray,
        terminated: BoolArray,
        truncated: BoolArray,
    ) -> tuple[BoolArray, bool]:
        """A tick's events and episode ends of the matches ``rows`` (``active``, ``terminated``
        and ``truncated`` updated); returns which of them the referee placed and whether an
        episode ended."""
        opts = self.opts
        limit = opts.max_episode_s
        cut = math.inf if limit is None else limit - 0.5 * self.tick_s
        placed = np.zeros(len(rows), dtype=bool)
        ticked_any = []
        ended = False
        for k, b in enumerate(rows.tolist()):
            step = steps[b]
            assert step is not None
            ticked = step.events
            goal = False
            if ticked:  # usually none
                placed[k] = any(e.kind in PLACEMENTS for e in ticked)
                goal = opts.end_on_goal and any(e.kind == EventKind.GOAL for e in ticked)
                self._events[b].extend(ticked)
                ticked_any.append(b)
                if placed[k]:
                    for codec in self.codecs[b].values():
                        codec.reset(forget=False)
                for reward in self.rewards.values():
                    reward.events(b, ticked)
            if step.done or goal:
                terminated[b] = True
                active[b] = False
                ended = True
            elif step.t_s >= cut:
                truncated[b] = True
                active[b] = False
                ended = True
        if ticked_any:
            changed = np.array(ticked_any, dtype=np.intp)
            self._frames(changed)
            self._score(changed)
        return placed, ended

    def _decode(self, actions: Any) -> list[dict[str, Command]]:
        """Every sub-env's commands, by match (the single env's checks, naming the sub-env):
        a float ``wheels`` batch in one pass over the array, anything else row by row."""
        given = actions if isinstance(actions, np.ndarray) else np.asarray(actions)
        n, teams = self.num_envs, self.teams
        if given.ndim == 0 or given.shape[0] != n:
            raise ValueError(
                f"actions must have one row per sub-env: shape ({n}, "
                f"{self._action_size}), got shape {given.shape}"
            )
        out: list[dict[str, Command]]
        if (
            self.opts.action == "wheels"
            and n >= _WHOLE_BATCH_DECODE
            and given.dtype in _FLOATS
            and given.shape == (n, self._action_size)
        ):
            values = given.astype(np.float64)
            nan = np.isnan(values).any(axis=1)
            if nan.any():
                self._refuse(int(np.flatnonzero(nan)[0]), "a wheels action has NaN entries")
            codecs = self.codecs[0]
            out = codecs[teams[0]].decode_wheels_rows(values[:: len(teams)])
            for k in range(1, len(teams)):
                rows = codecs[teams[k]].decode_wheels_rows(values[k :: len(teams)])
                for mine, theirs in zip(out, rows, strict=True):
                    mine.update(theirs)
            return out
        if n == 1:  # a batch of one: the single env's decoding as it is
            try:
                return [self.codecs[0][teams[0]].decode(given[0])]
            except ValueError as exc:
                self._refuse(0, str(exc))
        out = [{} for _ in range(self.size)]
        for j in range(n):
            b, t = divmod(j, len(teams))
            try:
                out[b].update(self.codecs[b][teams[t]].decode(given[j]))
            except ValueError as exc:
                self._refuse(j, str(exc))
        return out

    def _refuse(self, j: int, problem: str) -> NoReturn:
        b, t = divmod(j, len(self.teams))
        raise ValueError(f"sub-env {j} (match {b}, {self.teams[t]}): {problem}")

    def _commands(
        self, b: int, given: Mapping[str, Command] | None
    ) -> Mapping[str, Command] | None:
        """A tick's commands in match ``b`` (as the single env's)."""
        return tick_commands(self.codecs[b].values(), given)

    def _frames(self, rows: npt.NDArray[np.intp]) -> None:
        assert self.batch is not None
        matches = self.batch.matches
        for team in TEAMS:
            frames = self.frame_is_home[team]
            for b in rows.tolist():
                frames[b] = matches[b].frame_of(team) == HOME

    def _score(self, rows: npt.NDArray[np.intp]) -> None:
        """The score of matches ``rows`` (read at a reset and after events)."""
        assert self.batch is not None
        matches = self.batch.matches
        for b in rows.tolist():
            referee = matches[b].referee
            self._goals[b] = [referee.goals(side) for side in TEAMS]

    def _read(self, rows: npt.NDArray[np.intp] | slice) -> None:
        """The state rows ``rows`` (``ALL``: every match) of the next observations are cut from
        (the estimate or the truth)."""
        assert self.batch is not None
        matches = self.batch.matches
        if self.size == 1 and isinstance(rows, slice):
            self._read_one(matches[0])
            return
        chosen = matches if isinstance(rows, slice) else [matches[b] for b in rows.tolist()]
        if not chosen:
            return
        sources: list[Estimate] | list[Snapshot]
        rotated: BoolArray | None = None
        if self.opts.observation == "estimate":
            estimates = [m.estimate for m in chosen]
            if any(e.frame != HOME for e in estimates):
                rotated = np.array([e.frame != HOME for e in estimates], dtype=np.bool_)
            sources = estimates
        else:
            sources = [m.snapshot for m in chosen]
        if len(sources) == 1:
            self._fill_one(rows, sources[0], rotated)
            return
        k = len(sources)
        join = np.concatenate
        self.state.fill(
            rows,
            join([s.ball_position for s in sources]).reshape(k, 2),
            join([s.ball_velocity for s in sources]).reshape(k, 2),
            join([s.robot_pose for s in sources]).reshape(k, -1),
            join([s.robot_velocity for s in sources]).reshape(k, -1),
            rotated,
        )

    def _read_one(self, match: Match) -> None:
        """:meth:`_read` of a batch of one (its arrays as they are: fill broadcasts them)."""
        one: Estimate | Snapshot
        rotated = None
        if self.opts.observation == "estimate":
            one = match.estimate
            if one.frame != HOME:
                rotated = _ROTATED
        else:
            one = match.snapshot
        self._fill_one(ALL, one, rotated)

    def _fill_one(
        self,
        rows: npt.NDArray[np.intp] | slice,
        one: Estimate | Snapshot,
        rotated: BoolArray | None,
    ) -> None:
        """The state rows ``rows`` (one match's) from ``one``: its arrays as they are (the
        fill broadcasts them)."""
        self.state.fill(
            rows,
            one.ball_position.reshape(1, 2),
            one.ball_velocity.reshape(1, 2),
            one.robot_pose.reshape(1, -1),
            one.robot_velocity.reshape(1, -1),
            rotated,
        )

    def _observations(
        self, rows: npt.NDArray[np.intp] | slice, into: npt.NDArray[np.float32] | None = None
    ) -> npt.NDArray[np.float32]:
        """The observations of the sub-envs of matches ``rows`` (``ALL``: a fresh (num_envs, L)
        array), written into ``into`` when given."""
        teams = self.teams
        if len(teams) == 1:
            t = teams[0]
            frames = self.frame_is_home[t]
            obs = self.layouts[t].observe(self.state, frames if rows is ALL else frames[rows], rows)
            if into is None:
                return obs
            into[rows] = obs
            return into
        n_teams = len(teams)
        out = (
            into
            if into is not None
            else np.empty((self.num_envs, self.layouts[HOME].size), np.float32)
        )
        for k, t in enumerate(teams):
            obs = self.layouts[t].observe(self.state, self.frame_is_home[t][rows], rows)
            if isinstance(rows, slice):
                out[k::n_teams] = obs
            else:
                out[rows * n_teams + k] = obs
        return out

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
            "restart": restart_of(events),
            "t_s": match.world.time_s,
            "reward_terms": dict(
                zip(TERMS, self.rewards[self.teams[t]].terms[:, b].tolist(), strict=True)
            ),
        }

    def _infos(self, rows: npt.NDArray[np.intp] | slice) -> dict[str, Any]:
        """The batched info of the sub-envs of matches ``rows`` (``ALL``: every one), as
        Gymnasium's vector envs batch the single env's: arrays over the sub-envs, a ``_key``
        mask beside each key (one array for every key: which sub-envs the info is of)."""
        assert self.batch is not None
        if isinstance(rows, slice):
            return self._infos_of_all()
        n, teams, matches = self.num_envs, self.teams, self.batch.matches
        n_teams = len(teams)
        subs = (np.asarray(rows)[:, None] * n_teams + np.arange(n_teams)).ravel()
        mask = np.zeros(n, dtype=bool)
        mask[subs] = True

        def spread(values: npt.NDArray[Any]) -> npt.NDArray[Any]:
            """Per match (k,) -> per sub-env (n,), zeros where not given."""
            out = np.zeros(n, dtype=values.dtype)
            out[subs] = values if n_teams == 1 else np.repeat(values, n_teams)
            return out

        score: dict[str, Any] = {}
        goals = self._goals[rows]
        for k, side in enumerate(TEAMS):
            score[str(side)], score[f"_{side}"] = spread(goals[:, k]), mask
        events = np.empty(n, dtype=object)  # None everywhere
        restart = np.empty(n, dtype=object)
        all_events = self._events
        for j in subs.tolist():
            ev = all_events[j // n_teams]
            if ev:
                events[j] = [e.to_dict() for e in ev]
                restart[j] = restart_of(ev)
            else:
                events[j] = []
        t_s = spread(np.array([matches[b].world.time_s for b in rows.tolist()], dtype=np.float64))
        if n_teams == 1:
            values = self.rewards[teams[0]].terms[:, rows]
        else:
            both = np.stack([self.rewards[t].terms for t in teams], axis=2)  # (terms, B, teams)
            values = both[:, rows].reshape(len(TERMS), -1)
        terms: dict[str, Any] = {}
        for k, (name, masked) in enumerate(self._term_keys):
            column = np.zeros(n)
            column[subs] = values[k]
            terms[name] = column
            terms[masked] = mask
        return _batched_info(
            mask, score=score, events=events, restart=restart, t_s=t_s, reward_terms=terms
        )

    def _infos_of_all(self) -> dict[str, Any]:
        """:meth:`_infos` of every sub-env (each step's): the same dict, built without the
        masking of a subset."""
        assert self.batch is not None
        n, n_teams = self.num_envs, len(self.teams)
        mask = self._every_sub_env
        goals = (self._goals if n_teams == 1 else np.repeat(self._goals, n_teams, axis=0)).T.copy()
        score: dict[str, Any] = {}
        for k, side in enumerate(TEAMS):
            score[str(side)] = goals[k]
            score[f"_{side}"] = mask
        events = np.empty(n, dtype=object)  # None everywhere
        restart = np.empty(n, dtype=object)
        all_events = self._events
        for j in range(n):
            ev = all_events[j // n_teams]
            if ev:
                events[j] = [e.to_dict() for e in ev]
                restart[j] = restart_of(ev)
            else:
                events[j] = []
        t_s = np.array([m.world.time_s for m in self.batch.matches], dtype=np.float64)
        if n_teams == 1:
            values = self.rewards[self.team].terms.copy()
        else:
            t_s = np.repeat(t_s, n_teams)
            values = np.stack([self.rewards[t].terms for t in self.teams], axis=2).reshape(
                len(TERMS), n
            )
        terms: dict[str, Any] = {}
        for k, (name, masked) in enumerate(self._term_keys):
            terms[name] = values[k]
            terms[masked] = mask
        return _batched_info(
            mask, score=score, events=events, restart=restart, t_s=t_s, reward_terms=terms
        )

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


def _batched_info(mask: BoolArray, **values: Any) -> dict[str, Any]:
    """A batched info: each key's value and its ``_key`` mask (one array for every key)."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        out[key] = value
        out[f"_{key}"] = mask
    return out


def _truth(given: Sequence[Snapshot | Step | None]) -> tuple[Any, Any, Any]:
    """The (k, 2) ball positions, (k, N, 3) robot poses and (k, N, 2) wheel speeds of
    snapshots (or of steps' snapshots)."""
    snaps: list[Snapshot] = []
    for g in given:
        assert g is not None
        snaps.append(g.snapshot if isinstance(g, Step) else g)
    return (
        np.stack([s.ball_position for s in snaps]),
        np.stack([s.robot_pose for s in snaps]),
        np.stack([s.wheel_speed for s in snaps]),
    )
