"""Every number of the radio channel in one validated, frozen pydantic model.

Sourced values name their source (see ``reference/radio_dqn_notes.md`` section 2); the rest
say "our default". Scenarios build one :class:`RadioConfig` and hand it to
:class:`~fungus_world.radio.channel.RadioChannel`.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import ConfigDict, Field

from fungus_world.radio.phy import BITS_PER_SYMBOL, noise_floor_dbm, ofdm_rate_bps
from fungus_world.radio.units import mw_to_dbm, wavelength_m
from smca.finite import FiniteModel

PathLossModel = Literal["log_distance", "two_ray"]
FadingModel = Literal["rician", "rayleigh", "none"]
Modulation = Literal["bpsk", "qpsk", "16qam"]
ShadowingEnds = Literal["both", "receiver"]
SlotFading = Literal["draw", "average"]


@lru_cache(maxsize=64)
def _noise_floor_dbm(bandwidth_hz: float, noise_figure_db: float) -> float:
    """:func:`noise_floor_dbm` as a float, kept: every slot's measurement reads it."""
    return float(noise_floor_dbm(bandwidth_hz, noise_figure_db))


class RadioConfig(FiniteModel):
    """Physical-layer parameters of the OFDM link between robots."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # --- carrier and receiver -------------------------------------------------------------
    carrier_frequency_hz: float = Field(
        2.4e9, gt=0, description="carrier frequency (Hz); our default, 2.4 GHz ISM"
    )
    bandwidth_hz: float = Field(
        10e6,
        gt=0,
        description="channel bandwidth (Hz); 802.11 half-clocked OFDM (802.11-2007 cl. 17)",
    )
    noise_figure_db: float = Field(
        7.0, ge=0, description="receiver noise figure (dB); our default (notes: 5-9 dB)"
    )
    antenna_gain_dbi: float = Field(
        0.0, description="gain of each robot's antenna (dBi); our default, isotropic"
    )

    # --- large-scale path loss ------------------------------------------------------------
    path_loss_model: PathLossModel = Field(
        "log_distance",
        description="'log_distance' (Rappaport) or 'two_ray' (Gamma = -1 ground reflection); "
        "our default",
    )
    path_loss_exponent: float = Field(
        2.8,
        gt=0,
        description="log-distance exponent n; our default (notes: 2.8-3.5 in or under foliage)",
    )
    reference_distance_m: float = Field(
        1.0, gt=0, description="log-distance reference distance d0 (m); Rappaport, d0 = 1 m"
    )
    min_distance_m: float = Field(
        1.0,
        gt=0,
        description="distances below this are clamped to it (near field, co-located robots); "
        "our default",
    )
    antenna_height_m: float = Field(
        1.5,
        gt=0,
        description="antenna height above the ground (m); our default (notes: 0.5-2 m); the "
        "effective height adds the terrain height at the robot",
    )
    two_ray_null_floor_db: float = Field(
        20.0,
        ge=0,
        description="deepest two-ray interference null inside the breakpoint, in dB below free "
        "space; our default",
    )

    # --- shadowing ------------------------------------------------------------------------
    shadowing_sigma_db: float = Field(
        6.0, ge=0, description="log-normal shadowing std (dB); our default (notes: 4-8 dB)"
    )
    shadowing_decorrelation_m: float = Field(
        30.0,
        gt=0,
        description="Gudmundson decorrelation distance (m); our default (notes: 20-50 m)",
    )
    shadowing_resolution_m: float = Field(
        10.0, gt=0, description="grid spacing of the shadowing map (m); our default (notes: 5-10)"
    )
    shadowing_ends: ShadowingEnds = Field(
        "both",
        description="'both': a link's shadowing is (S(tx) + S(rx)) / sqrt(2), so either robot "
        "can move to a better spot and the std stays sigma; 'receiver': S(rx) only; our default",
    )

    # --- small-scale fading ---------------------------------------------------------------
    fading_model: FadingModel = Field(
        "rician", description="'rician', 'rayleigh' or 'none'; our default"
    )
    rician_k_db: float = Field(
        6.0,
        allow_inf_nan=True,  # -inf is Rayleigh; NaN and +inf are refused below
        lt=math.inf,
        description="Rician K-factor (dB), -inf gives Rayleigh; our default (notes: 6-10 dB LOS)",
    )
    slot_fading: SlotFading = Field(
        "draw",
        description="How a slot meets small-scale fading: 'draw', one fading value per link "
        "a slot, correlated slot to slot by the Doppler (right for a slot shorter than the "
        "coherence time, notes 2.4); 'average', a slot much longer than the coherence time "
        "whose packets meet the fading distribution: the reported RSSI and SINR are the "
        "slot's mean powers, and a packet's success probability is averaged over the "
        "signal's fading and each interferer's Rayleigh fading (fixed quadrature "
        "samples). Our default 'draw'.",
    )

    # --- foliage --------------------------------------------------------------------------
    foliage_enabled: bool = Field(
        False, description="add Weissberger foliage loss; our default, off (open field)"
    )
    foliage_density: float = Field(
        0.1,
        ge=0,
        le=1,
        description="fraction of the ground path inside canopy, used when no foliage-depth "
        "function is given; our default",
    )

    # --- OFDM link ------------------------------------------------------------------------
    modulation: Modulation = Field(
        "bpsk", description="subcarrier modulation; BPSK is the 802.11 OFDM base rate"
    )
    data_subcarriers: int = Field(
        48, gt=0, description="OFDM data subcarriers; 802.11-2007 clause 17"
    )
    ofdm_symbol_s: float = Field(8e-6, gt=0, description="OFDM symbol time (s); 802.11p, 8 us")
    coding_rate: float = Field(
        0.5, gt=0, le=1, description="convolutional code rate; 802.11 base rate, 1/2"
    )
    packet_bits: int = Field(
        8000, gt=0, description="bits per packet (one packet a slot); our default, 1000 bytes"
    )
    slot_duration_s: float = Field(
        0.01,
        gt=0,
        description="time between slots (s), also the fading AR(1) step; our default, 10 ms",
    )

    # --- transmit power -------------------------------------------------------------------
    max_tx_power_dbm: float = Field(
        20.0, description="maximum transmit power Q_U (dBm); 802.11p transmit class 20 dBm"
    )
    n_power_levels: int = Field(
        50,
        gt=0,
        description="L in the paper's eq. (1): level i in 0..L transmits i/L of the maximum "
        "power in mW (level 0 is silent)",
    )
    pa_efficiency: float = Field(
        0.3, gt=0, le=1, description="power-amplifier efficiency; our default (notes: 0.2-0.4)"
    )
    circuit_power_w: float = Field(
        0.0,
        ge=0,
        description="radio circuit power charged over the whole slot (W); our default, off",
    )

    # --- motion ---------------------------------------------------------------------------
    motion_kappa1: float = Field(
        7.4,
        ge=0,
        description="motion power slope kappa1 (W per m/s) in P = kappa1 v + kappa2; recalled "
        "from Yan and Mostofi (Pioneer 3-DX), unverified",
    )
    motion_kappa2: float = Field(
        0.29,
        ge=0,
        description="motion power offset kappa2 (W); recalled from Yan and Mostofi, unverified",
    )
    robot_speed_mps: float = Field(
        1.0, ge=0, description="robot speed (m/s); our default (notes: 0.5-2 m/s)"
    )

    # --- derived quantities ---------------------------------------------------------------
    @property
    def wavelength_m(self) -> float:
        """Carrier wavelength (m)."""
        return float(wavelength_m(self.carrier_frequency_hz))

    @property
    def bits_per_symbol(self) -> int:
        """Coded bits per subcarrier symbol of the configured modulation."""
        return BITS_PER_SYMBOL[self.modulation]

    @property
    def bit_rate_bps(self) -> float:
        """Information bit rate of the OFDM link (3 Mb/s for the defaults)."""
        return ofdm_rate_bps(
            self.data_subcarriers, self.bits_per_symbol, self.coding_rate, self.ofdm_symbol_s
        )

    @property
    def noise_floor_dbm(self) -> float:
        """Thermal noise over the bandwidth plus the noise figure."""
        return _noise_floor_dbm(self.bandwidth_hz, self.noise_figure_db)

    @property
    def packet_airtime_s(self) -> float:
        """Time one packet occupies the air at the link's bit rate."""
        return self.packet_bits / self.bit_rate_bps

    def tx_power_mw(self, level: ArrayLike) -> np.ndarray:
        """Transmit power (mW) of power level(s) ``level`` in 0..L: ``level / L`` of the max."""
        level = np.asarray(level)
        if np.any(level < 0) or np.any(level > self.n_power_levels):
            raise ValueError(f"power level must lie in 0..{self.n_power_levels}")
        return (level / self.n_power_levels) * 10.0 ** (self.max_tx_power_dbm / 10.0)

    def tx_power_dbm(self, level: ArrayLike) -> np.ndarray:
        """Transmit power (dBm) of power level(s) ``level``; level 0 gives -inf."""
        return mw_to_dbm(self.tx_power_mw(level))
