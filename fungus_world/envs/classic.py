"""One robot of the classic Fungus World as a Gymnasium environment.

``gymnasium.make("fungus_world/Classic-v0")`` after ``import fungus_world.envs``,
``gymnasium.make("fungus_world.envs:fungus_world/Classic-v0")`` after ``import gymnasium``
alone, or ``FungusWorldEnv(WorldConfig(size=12))``:

- action: ``Discrete(9)``, the :class:`~smca.core.action.Move` codes (0 stay, 1 N, 2 NE,
  ..., 8 NW); a refused move (block, border) leaves the robot where it is and still costs
  the move;
- observation: ``Box(0, 1, (n,), float32)``, the one-hot perception window at the config's
  ``radius``, the other-robots plane, energy / energy_cap and the disease flag (layout in
  :mod:`fungus_world.envs.observation`);
- reward: :class:`~fungus_world.envs.reward.ClassicReward` (score gained + 0.1 energy change
  - 10 on death, by default);
- ``terminated`` when the robot dies, ``truncated`` when ``max_cycles`` cycles have run;
- ``info``: cycle, energy, score, diseased, moved, entered (kind name), and at the end of
  an episode ``metrics``, the world's :meth:`~fungus_world.classic.WorldMetrics.summary`.

Seeding follows Gymnasium: ``reset(seed=s)`` seeds ``np_random``, and every reset draws the
world's seed from it, so ``reset(seed=s)`` fixes the whole episode and a following
``reset()`` gives a new, still determined one.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fungus_world.classic.config import WorldConfig
from fungus_world.classic.layout import Layout
from fungus_world.classic.render import render_text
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
from smca.core.action import MOVES
from smca.core.tunable import CellPixels, check_value

N_MOVES = len(MOVES)
"""Size of the action space: stay and the eight compass moves."""


class FungusWorldEnv(gym.Env[np.ndarray, np.int64]):
    """A single robot foraging in the classic Fungus World.

    Args:
        config: the world (a :class:`WorldConfig` or a mapping of its fields); it must have
            one robot. Its ``radius`` fixes the observation's window.
        layout: a hand-drawn world (see :mod:`fungus_world.classic.layout`) with robot ``0``.
        reward: the reward weights (a :class:`ClassicReward` or a mapping of its fields).
        max_cycles: episode length (default: the config's ``max_cycles``).
        render_mode: ``"ansi"`` (the text grid) or ``"rgb_array"``.
        cell_pixels: side of one cell in ``"rgb_array"`` frames.
    """

    metadata = {"render_modes": list(RENDER_MODES), "render_fps": 4}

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
        cell_pixels = check_value(CellPixels, cell_pixels, "cell_pixels")
        self.world = build_world(config, layout, max_cycles)
        if render_mode == "rgb_array":
            check_frame_fits(self.world.config, cell_pixels)
        if self.world.n_robots != 1:
            raise ValueError(
                f"robots: FungusWorldEnv drives one robot, the config has {self.world.n_robots}; "
                "use FungusWorldParallelEnv for many"
            )
        self.reward_weights = ClassicReward.coerce(reward)
        self.encoding = WindowObservation.for_world(self.world)
        self.observation_space = self.encoding.space()
        self.action_space = spaces.Discrete(N_MOVES)
        self.render_mode = render_mode
        self.cell_pixels = cell_pixels
        self._over = True

    @property
    def max_cycles(self) -> int:
        return self.world.config.max_cycles

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode; ``options`` is accepted and unused."""
        super().reset(seed=seed)
        self.world.reset(seed=draw_world_seed(self.np_random))
        self._over = False
        return self._observe(), self._status()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._over:
            raise RuntimeError("the episode is over (or never began): call reset() first")
        move = action_code(action, N_MOVES)
        world = self.world
        result = world.step_batch(np.array([move], dtype=np.int64), observe=False)
        reward = self.reward_weights(
            result.score_gained, result.energy_change, world.alive, result.died
        )
        terminated = bool(result.died[0])
        truncated = not terminated and world.cycle >= self.max_cycles
        info = self._status()
        info["moved"] = bool(result.moved[0])
        info["entered"] = world.table.names[int(result.entered[0])]
        if terminated or truncated:
            self._over = True
            info["metrics"] = world.metrics.summary()
        return self._observe(), float(reward[0]), terminated, truncated, info

    def render(self) -> str | np.ndarray | None:
        if self.render_mode == "ansi":
            return render_text(self.world)
        if self.render_mode == "rgb_array":
            return rgb_frame(self.world, self.cell_pixels)
        return None

    def _observe(self) -> np.ndarray:
        return self.encoding.observe(self.world, [0])[0]

    def _status(self) -> dict[str, Any]:
        world = self.world
        return {
            "cycle": world.cycle,
            "energy": float(world.energy[0]),
            "score": float(world.score[0]),
            "diseased": bool(world.diseased[0]),
        }
