"""Where an iteration of the link stands, slot by slot: what the scenario hands its
steps and its oracle, in a module of its own so that the oracle needs nothing of the
scenario's."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class LinkSlotState:
    """Where an iteration stands: the robots' positions, B's home (its roam disc's
    centre) and the last slot's reading (what the feedback channel reports)."""

    a: np.ndarray
    b: np.ndarray
    home: np.ndarray
    interferers: np.ndarray
    rssi: float
    sinr: float
    delivered: bool = False
    delivered_rate_mbps: float = 0.0
    level: int = 0
    moved: bool = False
    slot: int = 0

    @property
    def observation(self) -> np.ndarray:
        """t(l) = [RSSI(l-1), SINR(l-1)]."""
        return np.array([self.rssi, self.sinr])
