"""The paper's radio link (robots A and B) as a Gymnasium environment, one step a slot.

``gymnasium.make("fungus_world/RadioLink-v0", control="receiver")`` (after
``import fungus_world.envs``; or ``"fungus_world.envs:fungus_world/RadioLink-v0"`` after
``import gymnasium`` alone) or ``RadioLinkEnv(LinkConfig(), control="transmitter")``.
The channel, placements, interferers, energies and utilities are those of
:mod:`fungus_world.link` (the scenario MADQRL and tabular Q-learning are run on); this
module only hands one robot's decisions to outside RL code:

- ``control="receiver"``: the agent is B; action ``Discrete(N + 1)``, 0 stay and
  1..N a move of ``step_length_m`` (direction ``2 pi (i - 1) / N`` from north); A follows
  ``other`` (default: always full power L). Reward: v_B = SINR - D_S [moved].
- ``control="transmitter"``: the agent is A; action ``Discrete(L + 1)``, the power level
  0..L; B follows ``other`` (default: always stay). Reward: v_A = SINR - D_U y.

``other`` is ``"fixed"`` (``other_action``, or the defaults above), ``"random"`` (uniform
each slot, from the env's ``np_random``) or a callable ``f(t) -> action`` given the raw
last-slot ``[RSSI dBm, SINR dB]``. Rewards are in dB, times ``reward_scale``.

Observation, ``Box(-10, 10, ((d + 1) W + d,), float32)`` with d = 2, in the order of
MADQRL's state sequence mu(l) (so SB3 and MADQRL see the same information)::

    [t(l-W), y(l-W), ..., t(l-1), y(l-1), t(l)]

where t = ([RSSI dBm, SINR dB] + obs_offset) / obs_scale of a slot (the MADQRL defaults:
(RSSI + 100) / 50, SINR / 30), y = the agent's action in that slot / its action count,
and the pairs before the episode's first slot are zeros. ``window=0`` (the default) gives
just t(l), the two values of the last slot. Values are clipped to [-10, 10], far outside
anything the channel produces. t(0) of an episode is the scenario's full-power probe.

An episode is one iteration of ``config.slots`` slots (truncated after them; never
terminated). Seeding: ``reset(seed=s)`` seeds ``np_random`` and draws a new scenario seed
(a new shadowing map) from it; ``reset()`` runs the scenario's next iteration (new
placements and fading, the same map, so what a learner learned about places stays
true). ``reset(options={"link_seed": k})`` uses exactly the channel of
``run_link(config, seed=k)``. ``info`` holds the slot's measurements, energies and both
utilities, and at the episode's end ``summary`` (bits per joule, success rate, ...).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fungus_world.envs.worlds import action_code, draw_world_seed
from fungus_world.link import SLOT_ARRAYS, LinkConfig, LinkScenario, window_summary
from smca.core.tunable import Window, check_value

Control = Literal["receiver", "transmitter"]
CONTROLS: tuple[str, ...] = ("receiver", "transmitter")
OBS_LIMIT = 10.0
"""Observations are clipped to [-OBS_LIMIT, OBS_LIMIT] (RSSI -600..400 dBm by default)."""
OtherPolicy = Literal["fixed", "random"] | Callable[[np.ndarray], int]


def coerce_link_config(config: LinkConfig | Mapping[str, Any] | None) -> LinkConfig:
    """``config`` as a :class:`LinkConfig` (a mapping is validated; ``None``: defaults)."""
    if config is None:
        return LinkConfig()
    if isinstance(config, LinkConfig):
        return config
    if isinstance(config, Mapping):
        return LinkConfig.from_mapping(config)
    raise TypeError(f"config must be a LinkConfig or a mapping, not {type(config).__name__}")


class _LinkEpisode:
    """One iteration of a :class:`LinkScenario`, slot by slot: the scenario's own
    :meth:`~LinkScenario.begin_iteration` and :meth:`~LinkScenario.play_slot`, so a slot
    here is the slot there under the same actions."""

    def __init__(self, scenario: LinkScenario) -> None:
        self.scenario = scenario
        self.state = scenario.begin_iteration()

    @property
    def rssi(self) -> float:
        return self.state.rssi

    @property
    def sinr(self) -> float:
        return self.state.sinr

    def slot(self, level: int, move: int) -> dict[str, float]:
        """Play one slot; returns its record (the fields of :data:`SLOT_ARRAYS`)."""
        return self.scenario.play_slot(self.state, level, move)


class RadioLinkEnv(gym.Env[np.ndarray, np.int64]):
    """One robot of the two-robot radio link, the other following a fixed policy.

    Args:
        config: the scenario (a :class:`LinkConfig` or a mapping of its fields).
        control: ``"receiver"`` (the agent moves B) or ``"transmitter"`` (it sets A's power).
        other: the other robot's policy: ``"fixed"``, ``"random"`` or ``f(t) -> action``.
        other_action: the fixed policy's action (default: full power L for A, stay for B).
        window: W, past (t, y) pairs in the observation (0: just the last slot's t).
        obs_offset, obs_scale: t = (t_raw + obs_offset) / obs_scale, per [RSSI, SINR].
        reward_scale: the utility (dB) is multiplied by this.
        render_mode: ``"ansi"``, one line describing the last slot.
    """

    metadata = {"render_modes": ["ansi"], "render_fps": 4}

    def __init__(
        self,
        config: LinkConfig | Mapping[str, Any] | None = None,
        *,
        control: Control = "receiver",
        other: OtherPolicy = "fixed",
        other_action: int | None = None,
        window: int = 0,
        obs_offset: tuple[float, float] = (100.0, 0.0),
        obs_scale: tuple[float, float] = (50.0, 30.0),
        reward_scale: float = 1.0,
        render_mode: str | None = None,
    ) -> None:
        self.config = coerce_link_config(config)
        cfg = self.config
        if control not in CONTROLS:
            raise ValueError(f"unknown control {control!r}; use one of {', '.join(CONTROLS)}")
        if not (callable(other) or other in ("fixed", "random")):
            raise ValueError(f"other must be 'fixed', 'random' or a callable, not {other!r}")
        window = check_value(Window, window, "window")  # sizes the observation
        if len(obs_offset) != 2 or len(obs_scale) != 2 or 0.0 in tuple(obs_scale):
            raise ValueError("obs_offset and obs_scale need two entries, scales non-zero")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"unknown render_mode {render_mode!r}; use 'ansi' or None")
        self.control = control
        self.n_actions = cfg.moves + 1 if control == "receiver" else cfg.power_levels + 1
        self.other_actions = cfg.power_levels + 1 if control == "receiver" else cfg.moves + 1
        if other_action is None:
            other_action = cfg.power_levels if control == "receiver" else 0
        if not 0 <= other_action < self.other_actions:
            raise ValueError(
                f"other_action must lie in 0..{self.other_actions - 1}, got {other_action}"
            )
        self.other = other
        self.other_action = int(other_action)
        self.window = window
        self.reward_scale = float(reward_scale)
        self._offset = np.asarray(obs_offset, dtype=np.float64)
        self._scale = np.asarray(obs_scale, dtype=np.float64)
        size = 3 * window + 2
        self.observation_space = spaces.Box(-OBS_LIMIT, OBS_LIMIT, (size,), dtype=np.float32)
        self.action_space = spaces.Discrete(self.n_actions)
        self.render_mode = render_mode
        self.scenario: LinkScenario | None = None
        self._episode: _LinkEpisode | None = None
        self._history = np.zeros(3 * window, dtype=np.float64)
        self._records: dict[str, list[float]] = {}
        self._slot = 0
        self._last: dict[str, float] | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new iteration; a new scenario (shadowing map) when seeded (see the module
        docstring). ``options``: ``{"link_seed": k}`` picks the scenario seed itself."""
        super().reset(seed=seed)
        link_seed = (options or {}).get("link_seed")
        if link_seed is not None:
            self.scenario = LinkScenario(self.config, seed=int(link_seed), policy="random")
        elif seed is not None or self.scenario is None:
            seed_ = draw_world_seed(self.np_random)
            self.scenario = LinkScenario(self.config, seed=seed_, policy="random")
        self._episode = _LinkEpisode(self.scenario)
        self._history[:] = 0.0
        self._records = {name: [] for name in SLOT_ARRAYS}
        self._slot = 0
        self._last = None
        info = {
            "slot": 0,
            "rssi_dbm": self._episode.rssi,
            "sinr_db": self._episode.sinr,
            "link_seed": self.scenario.seed,
        }
        return self._observe(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        episode = self._episode
        if episode is None or self._slot >= self.config.slots:
            raise RuntimeError("the episode is over (or never began): call reset() first")
        mine = action_code(action, self.n_actions)
        theirs = self._other_choice(episode)
        level, move = (theirs, mine) if self.control == "receiver" else (mine, theirs)
        t = self._normalised() if self.window else None  # the window's last t
        record = episode.slot(level, move)
        self._push(t, mine)
        for name, value in record.items():
            self._records[name].append(value)
        self._slot += 1
        self._last = record
        utility = record["utility_b"] if self.control == "receiver" else record["utility_a"]
        truncated = self._slot >= self.config.slots
        info: dict[str, Any] = {"slot": self._slot, "moved": record["move"] != 0, **record}
        if truncated:
            arrays = {
                name: np.asarray(values, dtype=bool if name == "delivered" else np.float64)
                for name, values in self._records.items()
            }
            info["summary"] = window_summary(arrays)
        return self._observe(), float(utility * self.reward_scale), False, truncated, info

    def render(self) -> str | None:
        if self.render_mode != "ansi":
            return None
        episode = self._episode
        if episode is None:
            return "radio link: not reset"
        if self._last is None:
            return (
                f"slot 0/{self.config.slots}: probe RSSI {episode.rssi:.1f} dBm, "
                f"SINR {episode.sinr:.1f} dB"
            )
        r = self._last
        return (
            f"slot {self._slot}/{self.config.slots}: power {int(r['power_level'])}, "
            f"move {int(r['move'])}, A-B {r['distance_m']:.0f} m, RSSI {r['rssi_dbm']:.1f} dBm, "
            f"SINR {r['sinr_db']:.1f} dB, {'delivered' if r['delivered'] else 'lost'}"
        )

    # --- helpers --------------------------------------------------------------------------
    def _other_choice(self, episode: _LinkEpisode) -> int:
        if self.other == "fixed":
            return self.other_action
        if self.other == "random":
            return int(self.np_random.integers(self.other_actions))
        choice = int(self.other(np.array([episode.rssi, episode.sinr])))
        if not 0 <= choice < self.other_actions:
            raise ValueError(
                f"the other robot's policy chose {choice}, outside 0..{self.other_actions - 1}"
            )
        return choice

    def _normalised(self) -> np.ndarray:
        assert self._episode is not None
        raw = np.array([self._episode.rssi, self._episode.sinr])
        return (raw + self._offset) / self._scale

    def _push(self, t: np.ndarray | None, action: int) -> None:
        """Drop the oldest (t, y) pair of the window and append this slot's."""
        if self.window:
            h = self._history
            h[:-3] = h[3:]
            h[-3:-1] = t
            h[-1] = action / self.n_actions

    def _observe(self) -> np.ndarray:
        obs = np.concatenate([self._history, self._normalised()])
        return np.clip(obs, -OBS_LIMIT, OBS_LIMIT).astype(np.float32)
