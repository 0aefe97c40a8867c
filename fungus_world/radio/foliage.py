"""Excess loss of a path through vegetation (coffee rows, orchards).

Weissberger's model (230 MHz-95 GHz; notes 2.2 item 4): with f in GHz and foliage depth d
in metres, L = 0.45 f^0.284 d for 0 < d <= 14 and L = 1.33 f^0.284 d^0.588 for
14 < d <= 400. Depths beyond the model's 400 m validity are held at 400 m.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

WEISSBERGER_MAX_DEPTH_M = 400.0
"""Largest foliage depth Weissberger's fit covers."""


def weissberger_loss_db(depth_m: ArrayLike, frequency_hz: float) -> np.ndarray:
    """Foliage loss (dB) for a path crossing ``depth_m`` metres of canopy; 0 for no canopy."""
    d = np.minimum(np.asarray(depth_m, dtype=float), WEISSBERGER_MAX_DEPTH_M)
    f_term = (frequency_hz / 1e9) ** 0.284
    shallow = 0.45 * f_term * d
    deep = 1.33 * f_term * np.power(np.maximum(d, 14.0), 0.588)
    return np.where(d <= 0.0, 0.0, np.where(d <= 14.0, shallow, deep))
