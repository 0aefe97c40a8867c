"""OFDM radio channel between field robots: path loss, foliage, shadowing, fading, SINR, BER.

The physical layer of the agriculture field and of the two-robot link scenario
(DESIGN section 4.3; formulas and sources in ``reference/radio_dqn_notes.md`` section 2).
Scenarios build a :class:`RadioConfig`, create one :class:`RadioChannel` per episode or
world, and call :meth:`RadioChannel.measure` once a slot.
"""

from fungus_world.radio.channel import (
    FoliageDepth,
    LinkMeasurement,
    RadioChannel,
    SlotChannel,
    TerrainHeight,
)
from fungus_world.radio.config import RadioConfig
from fungus_world.radio.energy import (
    motion_energy_j,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
)
from fungus_world.radio.fading import (
    FadingProcess,
    doppler_hz,
    rayleigh_power,
    slot_correlation,
)
from fungus_world.radio.foliage import weissberger_loss_db
from fungus_world.radio.grid import RegularGrid
from fungus_world.radio.pathloss import (
    free_space_loss_db,
    log_distance_loss_db,
    two_ray_breakpoint_m,
    two_ray_loss_db,
)
from fungus_world.radio.phy import (
    BITS_PER_SYMBOL,
    THERMAL_NOISE_DBM_HZ,
    ber,
    ebn0_from_sinr,
    noise_floor_dbm,
    ofdm_rate_bps,
    packet_success_probability,
    rssi_dbm,
    sinr_db,
)
from fungus_world.radio.shadowing import ShadowingMap
from fungus_world.radio.special import bessel_j0, erfc
from fungus_world.radio.units import (
    SPEED_OF_LIGHT_M_S,
    db_to_linear,
    dbm_to_mw,
    dbm_to_w,
    linear_to_db,
    mw_to_dbm,
    wavelength_m,
)

__all__ = [
    "BITS_PER_SYMBOL",
    "SPEED_OF_LIGHT_M_S",
    "THERMAL_NOISE_DBM_HZ",
    "FadingProcess",
    "FoliageDepth",
    "LinkMeasurement",
    "SlotChannel",
    "RadioChannel",
    "RadioConfig",
    "RegularGrid",
    "ShadowingMap",
    "TerrainHeight",
    "ber",
    "bessel_j0",
    "db_to_linear",
    "dbm_to_mw",
    "dbm_to_w",
    "doppler_hz",
    "ebn0_from_sinr",
    "erfc",
    "free_space_loss_db",
    "linear_to_db",
    "log_distance_loss_db",
    "motion_energy_j",
    "move_energy_j",
    "mw_to_dbm",
    "noise_floor_dbm",
    "ofdm_rate_bps",
    "packet_success_probability",
    "rayleigh_power",
    "rssi_dbm",
    "sinr_db",
    "slot_correlation",
    "slot_transmit_energy_j",
    "transmit_energy_j",
    "two_ray_breakpoint_m",
    "two_ray_loss_db",
    "wavelength_m",
    "weissberger_loss_db",
]
