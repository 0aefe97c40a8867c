"""The ids of the Gymnasium and PettingZoo adapters, known without importing them (so
``smca list`` names them without loading gymnasium)."""

from __future__ import annotations

ENV_IDS: dict[str, str] = {
    "fungus_world/Classic-v0": "fungus_world.envs.classic:FungusWorldEnv",
    "fungus_world/RadioLink-v0": "fungus_world.envs.radio_link:RadioLinkEnv",
}
"""Gymnasium id -> entry point of every registered adapter."""

PETTINGZOO_FACTORIES: dict[str, str] = {
    "fungus_world.envs.parallel_env()": "every robot of a classic world at once (parallel API)",
    "fungus_world.envs.env()": "the same as an AEC env, through PettingZoo's parallel_to_aec",
}
"""PettingZoo factory -> what it makes."""
