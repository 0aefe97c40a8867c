"""Many robots of one classic Fungus World as a PettingZoo ``ParallelEnv``.

Agents are ``"robot_0"`` ... ``"robot_{k-1}"`` (robot ``i`` of the world). Each has
``Discrete(9)`` actions and the observation of :class:`~fungus_world.envs.FungusWorldEnv`
(layout in :mod:`fungus_world.envs.observation`); rewards follow
:class:`~fungus_world.envs.reward.ClassicReward`. All robots act in the same cycle: the
world resolves their moves together (no two robots in one cell, no swaps).

A robot that dies gets ``terminations[agent] = True`` in that step and leaves
:attr:`agents`; when ``max_cycles`` cycles have run, every remaining robot is truncated.
``step`` returns entries for the agents that were live when it was called; an agent left
out of ``actions`` stays, and actions for agents already gone are ignored. The info of an
agent whose episode ends holds ``metrics``, the world's metrics summary at that cycle, and
``robot_metrics``, its own record.

:func:`parallel_env` and :func:`env` are PettingZoo's factories (``env()`` the AEC form,
through PettingZoo's ``parallel_to_aec``).

Seeding: ``reset(seed=s)`` seeds the adapter's generator, from which every reset draws the
world's seed.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from fungus_world.classic.config import WorldConfig
from fungus_world.classic.layout import Layout
from fungus_world.classic.render import render_text
from fungus_world.envs.classic import N_MOVES
from fungus_world.envs.observation import WindowObservation
from fungus_world.envs.pixels import check_frame_fits, rgb_frame
from fungus_world.envs.reward import ClassicReward
from fungus_world.envs.worlds import (
    RENDER_MODES,
    action_code,
    build_world,
    check_render_mode,
    draw_world_seed,
)
from smca.core.tunable import CellPixels, check_value

AGENT_PREFIX = "robot_"
DEFAULT_ROBOTS = 4
"""Robots of the default world (no config, or a mapping without ``robots``)."""

ParallelStep = tuple[
    dict[str, np.ndarray],
    dict[str, float],
    dict[str, bool],
    dict[str, bool],
    dict[str, dict[str, Any]],
]
"""Observations, rewards, terminations, truncations and infos, by agent."""


def agent_name(robot: int) -> str:
    return f"{AGENT_PREFIX}{robot}"


class FungusWorldParallelEnv(ParallelEnv[str, np.ndarray, int]):
    """All robots of a classic world, acting at once.

    Args:
        config: the world (a :class:`WorldConfig` or a mapping of its fields); its
            ``robots`` is the number of agents (default :data:`DEFAULT_ROBOTS` when
            neither a config nor a layout says) and its ``radius`` fixes the window.
        layout: a hand-drawn world (see :mod:`fungus_world.classic.layout`).
        reward: the reward weights (a :class:`ClassicReward` or a mapping of its fields).
        max_cycles: episode length (default: the config's ``max_cycles``); may be changed
            between episodes by setting :attr:`max_cycles`, taking effect at the next reset.
        render_mode: ``"ansi"`` (the text grid) or ``"rgb_array"``.
        cell_pixels: side of one cell in ``"rgb_array"`` frames.
    """

    metadata = {
        "name": "fungus_world_classic_v0",
        "render_modes": list(RENDER_MODES),
        "render_fps": 4,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        config: WorldConfig | Mapping[str, Any] | None = None,
        *,
        layout: Layout | None = None,
        reward: ClassicReward | Mapping[str, Any] | None = None,
        max_cycles: int | None = None,
        render_mode: str | None = None,
        cell_pixels: int = 8,
    ) -> None:
        check_render_mode(render_mode)
        if config is None:
            config = {}
        if isinstance(config, Mapping) and "robots" not in config and layout is None:
            config = {**config, "robots": DEFAULT_ROBOTS}
        cell_pixels = check_value(CellPixels, cell_pixels, "cell_pixels")
        self.world = build_world(config, layout, max_cycles)
        if render_mode == "rgb_array":
            check_frame_fits(self.world.config, cell_pixels)
        self._layout = layout
        self.max_cycles = self.world.config.max_cycles
        self.reward_weights = ClassicReward.coerce(reward)
        self.encoding = WindowObservation.for_world(self.world)
        self.render_mode = render_mode
        self.cell_pixels = cell_pixels
        self.possible_agents = [agent_name(i) for i in range(self.world.n_robots)]
        self.agents: list[str] = []
        self._index = {agent: i for i, agent in enumerate(self.possible_agents)}
        self.observation_spaces = {agent: self.encoding.space() for agent in self.possible_agents}
        self.action_spaces = {agent: spaces.Discrete(N_MOVES) for agent in self.possible_agents}
        self._np_random: np.random.Generator | None = None

    def observation_space(self, agent: str) -> spaces.Box:
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.action_spaces[agent]

    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict[str, Any]]]:
        """A new episode; ``options`` is accepted and unused."""
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
        if self.max_cycles != self.world.config.max_cycles:
            self.world = build_world(self.world.config, self._layout, self.max_cycles)
        self.world.reset(seed=draw_world_seed(self._np_random))
        self.agents = list(self.possible_agents)
        robots = np.arange(self.world.n_robots)
        return self._observe(robots), self._statuses(robots)

    def step(self, actions: Mapping[str, Any]) -> ParallelStep:
        if not self.agents:
            raise RuntimeError("no agents are live: call reset() first")
        world = self.world
        moves = np.zeros(world.n_robots, dtype=np.int64)
        for agent, action in actions.items():
            if agent not in self._index:
                raise KeyError(f"unknown agent {agent!r}")
            moves[self._index[agent]] = action_code(action, N_MOVES, f"{agent}'s action")
        live = np.array([self._index[agent] for agent in self.agents], dtype=np.int64)
        result = world.step_batch(moves, observe=False)
        rewards = self.reward_weights(
            result.score_gained, result.energy_change, world.alive, result.died
        )
        died = result.died
        out_of_time = world.cycle >= self.max_cycles
        pairs = self._pairs(live)
        terminations = {agent: bool(died[i]) for agent, i in pairs}
        truncations = {agent: bool(out_of_time and not died[i]) for agent, i in pairs}
        ending = out_of_time or bool(died[live].any())
        metrics = world.metrics if ending else None
        summary = metrics.summary() if metrics is not None else {}
        names = world.table.names
        infos = self._statuses(live)
        for agent, i in pairs:
            info = infos[agent]
            info["moved"] = bool(result.moved[i])
            info["entered"] = names[int(result.entered[i])]
            if metrics is not None and (terminations[agent] or truncations[agent]):
                info["metrics"] = dict(summary)
                robot = metrics.robots[i].as_dict()
                robot.pop("energy_trace")
                info["robot_metrics"] = robot
        observations = self._observe(live)
        self.agents = [
            agent for agent in self.agents if not (terminations[agent] or truncations[agent])
        ]
        return (
            observations,
            {agent: float(rewards[i]) for agent, i in pairs},
            terminations,
            truncations,
            infos,
        )

    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "ansi":
            return render_text(self.world)
        if self.render_mode == "rgb_array":
            return rgb_frame(self.world, self.cell_pixels)
        return None

    def close(self) -> None:
        pass

    def _pairs(self, robots: np.ndarray) -> list[tuple[str, int]]:
        return [(self.possible_agents[i], i) for i in robots.tolist()]

    def _observe(self, robots: np.ndarray) -> dict[str, np.ndarray]:
        batch = self.encoding.observe(self.world, robots)
        return {self.possible_agents[i]: batch[j].copy() for j, i in enumerate(robots.tolist())}

    def _statuses(self, robots: np.ndarray) -> dict[str, dict[str, Any]]:
        world = self.world
        cycle = world.cycle
        energy = world.energy[robots].tolist()
        score = world.score[robots].tolist()
        diseased = world.diseased[robots].tolist()
        return {
            self.possible_agents[i]: {
                "cycle": cycle,
                "energy": energy[j],
                "score": score[j],
                "diseased": diseased[j],
            }
            for j, i in enumerate(robots.tolist())
        }


def parallel_env(**kwargs: Any) -> FungusWorldParallelEnv:
    """PettingZoo's ``parallel_env()`` factory: every robot of a classic world, acting at
    once; ``kwargs`` are :class:`FungusWorldParallelEnv`'s."""
    return FungusWorldParallelEnv(**kwargs)


def env(**kwargs: Any) -> AECEnv[str, np.ndarray, int]:
    """PettingZoo's ``env()`` factory: the same world as an AEC env (the robots choose in
    turn, ``robot_0`` first, and the world steps once all have chosen), through
    PettingZoo's own conversion of :func:`parallel_env` (which enforces the call order)."""
    return parallel_to_aec(parallel_env(**kwargs))
