"""Gymnasium and PettingZoo adapters of the testbed, for outside RL code.

Importing this package registers the Gymnasium ids::

    import gymnasium, fungus_world.envs
    env = gymnasium.make("fungus_world/Classic-v0")      # FungusWorldEnv
    env = gymnasium.make("fungus_world/RadioLink-v0")    # RadioLinkEnv

With ``import gymnasium`` alone, Gymnasium's ``module:id`` form imports this package
first: ``gymnasium.make("fungus_world.envs:fungus_world/Classic-v0")``. (Gymnasium 1.0
dropped the ``gymnasium.envs`` entry-point plugins of 0.2x, so no installed package can
register ids before it is imported.)

For PettingZoo it offers :class:`FungusWorldParallelEnv` and PettingZoo's factories,
``fungus_world.envs.parallel_env(...)`` (the parallel API) and ``fungus_world.envs.env(...)``
(the AEC API, through PettingZoo's own ``parallel_to_aec``). Gymnasium and PettingZoo are an
optional extra (``pip install smca[rl]``); the rest of ``fungus_world`` never imports them.
"""

from __future__ import annotations

try:
    import gymnasium
    import pettingzoo  # noqa: F401
except ImportError as exc:  # pragma: no cover - exercised in a subprocess test
    raise ImportError(
        f"fungus_world.envs needs gymnasium and pettingzoo ({exc.name} is missing): "
        "pip install smca[rl]"
    ) from exc

from fungus_world.env_ids import ENV_IDS
from fungus_world.envs.classic import N_MOVES, FungusWorldEnv
from fungus_world.envs.observation import ObservationParts, WindowObservation
from fungus_world.envs.parallel import FungusWorldParallelEnv, agent_name, env, parallel_env
from fungus_world.envs.reward import ClassicReward


def register_envs() -> None:
    """Register :data:`ENV_IDS` with Gymnasium (done on import; repeating it is harmless)."""
    for env_id, entry_point in ENV_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point=entry_point)


register_envs()


def __getattr__(name: str) -> object:
    # The radio link pulls in the learners (and torch); load it only when asked for.
    if name == "RadioLinkEnv":
        from fungus_world.envs.radio_link import RadioLinkEnv

        return RadioLinkEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "ENV_IDS",
    "N_MOVES",
    "ClassicReward",
    "FungusWorldEnv",
    "FungusWorldParallelEnv",
    "RadioLinkEnv",
    "ObservationParts",
    "WindowObservation",
    "agent_name",
    "env",
    "parallel_env",
    "register_envs",
]
