"""Learning agents play too: a MiroSot match as a Gymnasium env and as a PettingZoo env.

- ``gymnasium.make("mirosot_sim.envs:MiroSot-v0", scenario=..., ...)``: one team acts
  (:class:`~mirosot_sim.envs.gym_env.MiroSotEnv`); importing this package registers the id.
- ``gymnasium.make_vec("mirosot_sim.envs:MiroSot-v0", num_envs=B, vectorization_mode=
  "vector_entry_point", ...)``: B matches in one process as one native vector env
  (:class:`~mirosot_sim.envs.vector.MiroSotVectorEnv`).
- :func:`parallel_env` (``ParallelEnv``, robots as agents, both teams by default) and :func:`env`
  (its AEC form).

Agents act at one of three levels (wheel speeds, body speeds through the traction shaping, or a
target pose and arrival speed carried out by the Bezier planner with avoidance), observe the
vision estimate or the truth in their own team's frame, and are rewarded by named terms.
Everything is documented in ``docs/envs.md``. Needs the ``rl`` extra
(``pip install 'mirosot-sim[rl]'``): gymnasium here, pettingzoo on first use of
:func:`parallel_env` / :func:`env`; the rest of the simulator never imports either.
"""

from __future__ import annotations

from typing import Any

INSTALL_HINT = "pip install 'mirosot-sim[rl]'"
ENV_ID = "MiroSot-v0"

try:
    import gymnasium
except ModuleNotFoundError as exc:  # pragma: no cover - the extra is missing
    raise ModuleNotFoundError(
        f"mirosot_sim.envs needs the rl extra ({exc.name} missing): {INSTALL_HINT}"
    ) from None

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="mirosot_sim.envs.gym_env:MiroSotEnv",
        vector_entry_point="mirosot_sim.envs.vector:MiroSotVectorEnv",
    )

__all__ = [
    "ENV_ID",
    "MiroSotEnv",
    "MiroSotParallelEnv",
    "MiroSotVectorEnv",
    "env",
    "parallel_env",
]

_LAZY = {
    "MiroSotEnv": "mirosot_sim.envs.gym_env",
    "MiroSotParallelEnv": "mirosot_sim.envs.parallel",
    "MiroSotVectorEnv": "mirosot_sim.envs.vector",
    "parallel_env": "mirosot_sim.envs.parallel",
    "env": "mirosot_sim.envs.parallel",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        try:
            module = importlib.import_module(_LAZY[name])
        except ModuleNotFoundError as exc:
            if exc.name in ("pettingzoo", "gymnasium"):
                raise ModuleNotFoundError(
                    f"mirosot_sim.envs.{name} needs the rl extra ({exc.name} missing): "
                    f"{INSTALL_HINT}"
                ) from None
            raise
        return getattr(module, name)
    raise AttributeError(f"module 'mirosot_sim.envs' has no attribute {name!r}")
