"""A Gymnasium vector env's step read env by env, whatever its autoreset mode.

Gymnasium 1.x vector envs batch a step's ``info`` into one dict (each key an array over the envs
with a boolean mask ``_key`` saying which envs have it, nested dicts likewise) and restart an
ended episode in one of three modes (``metadata["autoreset_mode"]``; Gymnasium takes
``NEXT_STEP`` when an env does not say):

- ``SAME_STEP``: the ending step already returns the next episode's first observation; the last
  observation and the ending step's info are in ``info["final_obs"]`` and
  ``info["final_info"]``, the step's info is the new episode's reset info.
- ``NEXT_STEP``: the ending step returns the last observation; the next ``step`` resets that env
  (its action ignored, reward 0).
- ``DISABLED``: the user resets ended envs (``reset(options={"reset_mask": ...})``).

:func:`step_and_restart` turns any of them into the form libraries like Stable-Baselines3 expect:
every env that ended is already restarted, its last observation and the ending step's info kept
beside it (``NEXT_STEP`` and ``DISABLED`` envs are restarted at once through ``reset_mask``, so
no step is lost to an ignored action). :func:`split_infos` gives one plain dict per env (numpy
scalars as Python numbers, as a single env's info). No learning library is imported here.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import concatenate, create_empty_array, iterate


def autoreset_mode(venv: gym.vector.VectorEnv[Any, Any, Any]) -> AutoresetMode:
    """The mode ``venv`` declares in its metadata (a name or an :class:`AutoresetMode`), or
    ``NEXT_STEP`` when it declares none, as Gymnasium takes it (ValueError for another value)."""
    mode = venv.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    if isinstance(mode, AutoresetMode):
        return mode
    try:
        return AutoresetMode(mode)
    except ValueError:
        names = ", ".join(m.value for m in AutoresetMode)
        raise ValueError(
            f"the vector env's metadata['autoreset_mode'] is {mode!r}; expected one of {names}"
        ) from None


def split_infos(infos: Mapping[str, Any], num_envs: int) -> list[dict[str, Any]]:
    """One dict per env from a vector env's batched ``infos``: a key goes to the envs its mask
    ``_key`` marks (every env when it has no mask), a nested dict is split the same way, an
    array whose first axis is ``num_envs`` gives each env its row and any other value is given
    to every env as it is. The masks themselves are left out; numpy scalars become Python's."""
    out: list[dict[str, Any]] = [{} for _ in range(num_envs)]
    for key, value in infos.items():
        if key.startswith("_") and key[1:] in infos:
            continue  # the mask of key[1:]
        mask = infos.get(f"_{key}")
        if isinstance(value, Mapping):
            rows: Any = split_infos(value, num_envs)
        elif isinstance(value, np.ndarray) and value.shape[:1] == (num_envs,):
            rows = value
        else:
            rows = None
        for i, info in enumerate(out):
            if mask is None or mask[i]:
                info[key] = value if rows is None else _entry(rows[i])
    return out


def _entry(value: Any) -> Any:
    """One env's entry: a numpy scalar as a Python number, an array row as its own copy."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.copy()
    return value


def copied(obs: Any) -> Any:
    """A batched observation that no later step of the env can change (arrays copied)."""
    if isinstance(obs, np.ndarray):
        return obs.copy()
    if isinstance(obs, dict):
        return {k: copied(v) for k, v in obs.items()}
    if isinstance(obs, tuple):
        return tuple(copied(v) for v in obs)
    return copy.deepcopy(obs)


@dataclass
class RestartedStep:
    """A vector step with every ended episode already restarted.

    ``obs``: the batched observations (an ended env's row is its new episode's first);
    ``infos``: each env's info of this step (an ended env's: its ending step's);
    ``final_obs``: an ended env's last observation, None for the others;
    ``reset_infos``: an ended env's reset info of its new episode, None for the others."""

    obs: Any
    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    infos: list[dict[str, Any]]
    final_obs: list[Any]
    reset_infos: list[dict[str, Any] | None]


def reset_all(
    venv: gym.vector.VectorEnv[Any, Any, Any],
    seeds: Sequence[int | None],
    options: Sequence[Mapping[str, Any]],
) -> tuple[Any, list[dict[str, Any]]]:
    """Reset every env: env i with ``seeds[i]`` (all None: unseeded), the one ``options`` dict
    that all envs share (a Gymnasium vector env takes one; ValueError when they differ)."""
    n = venv.num_envs
    if len(seeds) != n or len(options) != n:
        raise ValueError(f"{n} envs need {n} seeds and {n} options")
    seed: Any = None  # a list: Gymnasium's vector envs take one seed per env
    if any(s is not None for s in seeds):
        seed = [None if s is None else int(s) for s in seeds]
    first = dict(options[0])
    if any(dict(o) != first for o in options[1:]):
        raise ValueError(
            "a Gymnasium vector env resets all its envs with one options dict: "
            "give every env the same reset options"
        )
    obs, infos = venv.reset(seed=seed, options=first or None)
    return copied(obs), split_infos(infos, n)


def step_and_restart(venv: gym.vector.VectorEnv[Any, Any, Any], actions: Any) -> RestartedStep:
    """Step every env of ``venv`` with ``actions`` and restart the envs whose episode ended."""
    obs, rewards, terminated, truncated, infos = venv.step(actions)
    n = venv.num_envs
    terminated = np.asarray(terminated, dtype=np.bool_)
    truncated = np.asarray(truncated, dtype=np.bool_)
    ended = terminated | truncated
    out = RestartedStep(
        None, np.array(rewards), terminated, truncated, split_infos(infos, n), [None] * n,
        [None] * n,
    )  # fmt: skip
    if not ended.any() or autoreset_mode(venv) == AutoresetMode.SAME_STEP:
        out.obs = copied(obs)
        for i in np.flatnonzero(ended).tolist():
            info = out.infos[i]
            if "final_obs" not in info:
                raise ValueError(
                    f"env {i} of the vector env ended an episode without info['final_obs'] "
                    "(its metadata says autoreset_mode SAME_STEP)"
                )
            out.final_obs[i] = info.pop("final_obs")
            out.infos[i] = dict(info.pop("final_info", {}))
            out.reset_infos[i] = info  # what is left: the new episode's reset info
        return out
    # NEXT_STEP or DISABLED: restart the ended envs now
    rows = [copy.deepcopy(r) for r in iterate(venv.observation_space, obs)]
    new_obs, new_infos = venv.reset(options={"reset_mask": ended.copy()})
    fresh = list(iterate(venv.observation_space, new_obs))
    new_split = split_infos(new_infos, n)
    for i in np.flatnonzero(ended).tolist():
        out.final_obs[i], rows[i] = rows[i], copy.deepcopy(fresh[i])
        out.reset_infos[i] = new_split[i]
    space = venv.single_observation_space
    buffer: Any = create_empty_array(space, n)
    out.obs = concatenate(space, rows, buffer)
    return out
