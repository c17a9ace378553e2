"""Any Gymnasium vector env as a Stable-Baselines3 ``VecEnv``: ``SB3VecEnv(venv)``.

``venv`` is a :class:`gymnasium.vector.VectorEnv` in any autoreset mode (``SAME_STEP`` natively,
``NEXT_STEP`` and ``DISABLED`` restarted at once, :mod:`.autoreset`): the native
``MiroSot-v0`` vector env, or ``gymnasium.make_vec(..., vectorization_mode="sync"|"async")``.
What Stable-Baselines3 expects of a ``VecEnv`` holds:

- ``step_async`` / ``step_wait`` (and ``step``): observations, float32 rewards, ``dones``
  (terminated or truncated) and one info dict per env; an env whose episode ended is already
  restarted, its last observation in ``info["terminal_observation"]`` and
  ``info["TimeLimit.truncated"]`` true when the episode was cut rather than ended; the new
  episode's reset info in ``reset_infos[i]``.
- ``reset()`` with the seeds of ``seed(s)`` (env i gets ``s + i``, once) and the options of
  ``set_options`` (one dict for all envs: a Gymnasium vector env takes one).
- ``render()``: the frames of the envs tiled (or the vector env's own tiled frame);
  ``get_images()``: one frame per env.
- ``get_attr`` / ``set_attr`` / ``env_method`` / ``env_is_wrapped``: on each sub-env when the
  vector env holds them (``sync``), through its ``get_attr`` / ``set_attr`` / ``call`` otherwise
  (``async``: ``env_method`` then on every env only), and on the vector env itself when it has
  neither (a native vector env: its attribute, the same for every index).

Needs the ``sb3`` extra (``pip install 'mirosot-sim[sb3]'``: stable-baselines3 and torch).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from mirosot_sim.envs.autoreset import reset_all, step_and_restart

INSTALL_HINT = "pip install 'mirosot-sim[sb3]'"

try:
    from stable_baselines3.common import env_util
    from stable_baselines3.common.vec_env import VecEnv
    from stable_baselines3.common.vec_env.base_vec_env import tile_images
except ModuleNotFoundError as exc:  # pragma: no cover - the extra is missing
    raise ModuleNotFoundError(
        f"mirosot_sim.envs.sb3 needs the sb3 extra ({exc.name} missing): {INSTALL_HINT}"
    ) from None

__all__ = ["SB3VecEnv"]

Indices = None | int | Iterable[int]


class SB3VecEnv(VecEnv):  # type: ignore[misc]  # VecEnv is untyped here (mypy skips SB3)
    """A Stable-Baselines3 ``VecEnv`` stepping the Gymnasium vector env ``venv``."""

    def __init__(self, venv: gym.vector.VectorEnv[Any, Any, Any]) -> None:
        if not isinstance(venv, gym.vector.VectorEnv):
            raise TypeError(
                f"SB3VecEnv wraps a gymnasium.vector.VectorEnv, got {type(venv).__name__} "
                "(a single env: gymnasium.make_vec or stable_baselines3's DummyVecEnv)"
            )
        self.venv = venv
        self._actions: Any = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        own: dict[str, Any] = self.__dict__["metadata"]  # SB3's render modes
        self.metadata = {**venv.metadata, **own}  # and the vector env's render_fps

    # --- stepping ---------------------------------------------------------------------------
    def reset(self) -> Any:
        obs, infos = reset_all(self.venv, self._seeds, self._options)
        self.reset_infos = infos
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> tuple[Any, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async(actions)")
        actions, self._actions = self._actions, None
        out = step_and_restart(self.venv, actions)
        dones = out.terminated | out.truncated
        infos = out.infos
        for i, info in enumerate(infos):
            info["TimeLimit.truncated"] = bool(out.truncated[i] and not out.terminated[i])
            if dones[i]:
                info["terminal_observation"] = out.final_obs[i]
                self.reset_infos[i] = out.reset_infos[i] or {}
        return out.obs, out.rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    # --- frames -----------------------------------------------------------------------------
    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            warnings.warn(
                f"The render mode is {self.render_mode}, but get_images needs rgb_array",
                stacklevel=2,
            )
            return [None] * self.num_envs
        frames = self.venv.render()
        if not isinstance(frames, np.ndarray):
            return [None] * self.num_envs if frames is None else [np.asarray(f) for f in frames]
        call = getattr(self.venv, "call", None)  # the vector env tiles its own frames
        if not callable(call):
            raise NotImplementedError("this vector env renders one tiled frame: use render()")
        return list(call("render"))

    def render(self, mode: str | None = None) -> np.ndarray | None:
        if self.render_mode == "rgb_array" and mode in (None, "rgb_array"):
            frames = self.venv.render()
            if isinstance(frames, np.ndarray):
                return frames
            return np.asarray(tile_images(list(frames or ())))
        if self.render_mode == "human" and mode in (None, "human"):
            self.venv.render()
            return None
        out: np.ndarray | None = super().render(mode=mode)
        return out

    # --- attributes -------------------------------------------------------------------------
    def _sub_envs(self) -> list[gym.Env[Any, Any]] | None:
        """The vector env's sub-envs when it holds them (``SyncVectorEnv``), else None."""
        envs = getattr(self.venv.unwrapped, "envs", None)
        if isinstance(envs, list | tuple) and all(isinstance(e, gym.Env) for e in envs):
            return list(envs)
        return None

    def _indices(self, indices: Indices) -> list[int]:
        chosen = list(self._get_indices(indices))
        for i in chosen:
            if not 0 <= i < self.num_envs:
                raise IndexError(f"env index {i} out of range for {self.num_envs} envs")
        return chosen

    def _every(self, indices: Indices) -> bool:
        return self._indices(indices) == list(range(self.num_envs))

    def get_attr(self, attr_name: str, indices: Indices = None) -> list[Any]:
        chosen = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            return [envs[i].get_wrapper_attr(attr_name) for i in chosen]
        getter = getattr(self.venv, "get_attr", None)
        if callable(getter):
            values = list(getter(attr_name))
            return [values[i] for i in chosen]
        value = getattr(self.venv, attr_name)
        return [value for _ in chosen]

    def set_attr(self, attr_name: str, value: Any, indices: Indices = None) -> None:
        chosen = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            for i in chosen:
                envs[i].set_wrapper_attr(attr_name, value)
            return
        setter = getattr(self.venv, "set_attr", None)
        if callable(setter):
            values = list(self.get_attr(attr_name))
            for i in chosen:
                values[i] = value
            setter(attr_name, values)
            return
        if not self._every(indices):
            raise ValueError(
                f"set_attr({attr_name!r}) on some envs: this vector env has one {attr_name!r} "
                "for all its envs"
            )
        setattr(self.venv, attr_name, value)

    def env_method(
        self, method_name: str, *method_args: Any, indices: Indices = None, **method_kwargs: Any
    ) -> list[Any]:
        chosen = self._indices(indices)
        envs = self._sub_envs()
        if envs is not None:
            return [
                envs[i].get_wrapper_attr(method_name)(*method_args, **method_kwargs) for i in chosen
            ]
        if not self._every(indices):
            raise ValueError(
                f"env_method({method_name!r}) on some envs: this vector env calls a method of "
                "all its envs at once"
            )
        call = getattr(self.venv, "call", None)
        if callable(call):
            return list(call(method_name, *method_args, **method_kwargs))
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in chosen]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper[Any, Any, Any, Any]], indices: Indices = None
    ) -> list[bool]:
        chosen = self._indices(indices)
        envs = self._sub_envs()
        if envs is None:
            return [False for _ in chosen]
        return [bool(env_util.is_wrapped(envs[i], wrapper_class)) for i in chosen]
