"""Every parameter of the agriculture field in one validated, frozen model.

The field is the paper's section III: a 1000 m x 1000 m coffee plantation on a grid of
cells, robots of several task kinds, a task pipeline that is a DAG, and the radio they
coordinate over. Values from the paper or the notes name their source; the rest say "ours".
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Literal

import networkx as nx
import numpy as np
from pydantic import (
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)

from fungus_world.field.links import FieldLink, pipeline_links
from fungus_world.field.mindconfig import FieldMinds
from fungus_world.link.presets import PresetConfig
from fungus_world.radio import (
    RadioConfig,
    move_energy_j,
    slot_transmit_energy_j,
    transmit_energy_j,
)
from fungus_world.radio_learning import TUNED_LEARNING, tuned_epsilon
from smca.finite import FiniteModel


class TaskSpec(FiniteModel):
    """One task of the pipeline, the robots that do it, and how long a cell takes.

    A cell's duration (slots) is
    ``max(1, round(base_slots * (1 + moisture_factor * (moisture - 0.5))
    * (1 + slope_factor * slope)))`` where moisture is the cell's soil moisture in [0, 1]
    and slope its terrain grade (rise over run, m/m). A negative ``moisture_factor`` makes
    wet soil faster: ploughing's -1 takes 0.5 x base on soaked soil and 1.5 x on dry soil.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1, description="Task name, unique in the pipeline.")
    robots: int = Field(2, ge=0, description="Robots of this kind (ours: 2 each).")
    base_slots: int = Field(4, ge=1, description="Slots a cell takes at moisture 0.5, flat.")
    moisture_factor: float = Field(
        0.0, ge=-2.0, le=2.0, description="Duration change per unit of moisture above 0.5."
    )
    slope_factor: float = Field(0.0, ge=0.0, description="Duration change per unit of grade.")
    work_energy_j: float = Field(
        500.0, ge=0.0, description="Battery energy per slot of work (J); ours."
    )


DEFAULT_TASKS: tuple[TaskSpec, ...] = (
    TaskSpec(name="ploughing", base_slots=6, moisture_factor=-1.0),
    TaskSpec(name="levelling", base_slots=4, slope_factor=5.0),
    TaskSpec(name="manuring", base_slots=2),
    TaskSpec(name="sowing", base_slots=3),
)
"""The paper's four tasks (section III). Ours: the durations; ploughing is faster on wet
soil (the paper's example), levelling slower on slopes."""

DEFAULT_EDGES: tuple[tuple[str, str], ...] = (
    ("ploughing", "levelling"),
    ("levelling", "manuring"),
    ("manuring", "sowing"),
)
"""ploughing -> levelling -> manuring -> sowing (DESIGN 4.2)."""

DEFAULT_FIELD_RADIO = RadioConfig(
    path_loss_model="two_ray",
    foliage_enabled=True,
    n_power_levels=50,
    circuit_power_w=0.5,
    slot_fading="average",
)
"""The field's radio: the radio defaults except two-ray path loss (so terrain height
changes the link, notes 2.2), foliage loss through tree cells, L = 50 power levels (the
paper's eq. 1), as in the link scenario 0.5 W of circuit power while transmitting
(ours), and fading averaged over the slot (ours): a slot of 100 s is thousands of
coherence times (some 50 ms at 1 m/s and 2.4 GHz, notes 2.4), so its stream meets the
fading distribution rather than one fade."""

FIELD_PRESETS: dict[str, dict[str, Any]] = {
    "paper": {},
    "tuned": {
        "radio": {"n_power_levels": 10, "circuit_power_w": 0.0},
        "transmission": "packet",
        "minds": {
            "deliberative": False,
            "mobility": "sender",
            "silent_level": True,
            "transmitter_utility": "sinr",
            "power_cost_db": 0.5,
            "move_cost_db": 2.0,
            "learning": {
                **TUNED_LEARNING,
                "transmitter_epsilon": tuned_epsilon(11),
                "receiver_epsilon": tuned_epsilon(9),
            },
        },
    },
}
"""Changes to the FieldConfig defaults (the paper preset) that make each preset. tuned:
the field and minds before they followed the paper (one packet a message, no circuit
power, no BDI layer, the sender moves after its own failed transmission, 10 power levels
and a silent one) with the tuned learners."""


class FieldOracleSettings(FiniteModel):
    """The oracle arm: it knows the slot's true channel and the shadowing map."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    success: float = Field(
        0.99,
        gt=0,
        lt=1,
        description="A level 'delivers' when the slot's packet success probability at "
        "that level reaches this; the oracle sends at the lowest such level (when none "
        "does, at the level of most bits - lambda energy, lambda the bits per joule of a "
        "delivering full-power slot: full power on a marginal link, level 1 on a "
        "hopeless one). Ours.",
    )
    rule: Literal["best", "lowest"] = Field(
        "best",
        description="How the oracle picks a level: 'best', each link's level of most "
        "bits - lambda energy given the others' levels (best responses until none "
        "changes; where a link's success jumps from 0 to 1 with its power, as with one "
        "fade a slot, that is the lowest level that delivers, and where it rises "
        "gradually, as averaged over fading, it weighs a little success against a lot "
        "of energy); 'lowest', the lowest level that delivers (success reaches "
        "`success`). Ours.",
    )
    repositions: bool = Field(
        True,
        description="Whether the oracle's receivers reposition (False: power alone, to "
        "see what each part of the headroom is worth).",
    )
    knows_fading: bool = Field(
        True,
        description="Whether the oracle's power levels know this slot's small-scale "
        "fading (True: the true channel of the slot) or only the mean channel (path "
        "loss, foliage, shadowing: what a learner could come to know), to see how much "
        "of the headroom is foresight of fading.",
    )


class FieldConfig(PresetConfig, FiniteModel):
    """Parameters of one agriculture field.

    Loaders and the constructor raise :class:`~fungus_world.errors.ConfigError`.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)
    config_name: ClassVar[str] = "field"
    presets: ClassVar[Mapping[str, Mapping[str, Any]]] = FIELD_PRESETS

    size_m: float = Field(1000.0, gt=0, description="Side of the square field (m); the paper.")
    rows: int = Field(20, ge=2, description="Cell rows (ours: 20 x 20 cells of 50 m).")
    cols: int = Field(20, ge=2, description="Cell columns.")

    tasks: tuple[TaskSpec, ...] = Field(DEFAULT_TASKS, description="The tasks, any order.")
    edges: tuple[tuple[str, str], ...] = Field(
        DEFAULT_EDGES,
        description="Pipeline edges (before, after): a cell's task may start once all its "
        "predecessors are done on that cell. Must form a DAG over the task names.",
    )

    terrain_relief_m: float = Field(
        8.0, ge=0, description="Std of the smooth terrain height field (m); ours."
    )
    terrain_correlation_m: float = Field(
        250.0, gt=0, description="Length scale of the terrain's hills (m); ours."
    )
    ridge_height_m: float = Field(
        1.0, ge=0, description="Height of the coffee-row ridges (m); ours."
    )
    ridge_period_cells: int = Field(
        2, ge=2, description="Rows between ridge crests (a ridge every other row); ours."
    )
    moisture_mean: float = Field(0.5, ge=0, le=1, description="Mean soil moisture; ours.")
    moisture_std: float = Field(0.2, ge=0, description="Std of the moisture field; ours.")
    moisture_correlation_m: float = Field(
        150.0, gt=0, description="Length scale of the moisture field (m); ours."
    )
    moisture_downhill: float = Field(
        0.5,
        ge=0,
        le=1,
        description="Weight of lowness in moisture (water gathers downhill): moisture is "
        "(1 - w) * random field + w * inverted height, each scaled to the mean and std; ours.",
    )

    rock_fraction: float = Field(0.03, ge=0, lt=1, description="Share of rock cells; ours.")
    tree_fraction: float = Field(0.05, ge=0, lt=1, description="Share of tree cells; ours.")
    tree_canopy_m: float = Field(
        10.0,
        ge=0,
        description="Foliage depth (m) a path gains per tree cell it crosses (Weissberger "
        "loss when radio.foliage_enabled); ours.",
    )
    chargers: int = Field(4, ge=0, description="Charging stations (in place of fungus); ours.")

    battery_capacity_j: float = Field(
        60_000.0, gt=0, description="Battery of every robot (J); its energy. Ours."
    )
    battery_start: float = Field(
        1.0, gt=0, le=1, description="Battery at reset, as a fraction of capacity; ours."
    )
    charge_power_w: float = Field(
        400.0, ge=0, description="Charging power on a charger cell (W); ours."
    )

    radius: int = Field(3, ge=1, description="Perception window radius (cells); ours.")
    slots: int = Field(200, gt=0, description="T, slots per iteration; ours.")
    slot_duration_s: float | None = Field(
        None,
        gt=0,
        description="Length of a slot (s); None: the time to cross one cell at "
        "radio.robot_speed_mps (50 s for the defaults).",
    )
    transmission: Literal["stream", "slot", "packet"] = Field(
        "stream",
        description="'stream' (the paper preset): Algorithm 1 every slot: every link of "
        "the pipeline (fungus_world.field.links: the j-th robot of a task's crew to the "
        "j-th of its successor's, one channel per pipeline edge) streams for the whole "
        "slot at the link rate (sensor data, with the head message for the receiver's "
        "crew riding on its first packet), so the receiver has a fresh reading and the "
        "sender a fresh acknowledgement every slot; 'slot': only robots with a queued "
        "message stream, to the nearest robot of the message's kind; 'packet': as "
        "'slot', one packet of radio.packet_bits a message (the field before). Ours.",
    )
    reposition_m: float = Field(
        10.0,
        gt=0,
        description="Length of a repositioning step (m), along each axis: the link "
        "scenario's step, far below a 100 m task move (a step of 10 m costs 77 J at the "
        "radio's motion power). Ours.",
    )
    reposition_reach_m: float | None = Field(
        None,
        ge=0,
        description="How far (m, on each axis) a robot may reposition from its cell's "
        "centre; None: the largest whole number of steps below half a cell, so a robot "
        "stays in its cell (40 m in 100 m cells, 20 m in 50 m cells). Ours.",
    )
    oracle: FieldOracleSettings = Field(
        default_factory=lambda: FieldOracleSettings(),
        description="The oracle arm (fungus_world.field.oracle).",
    )
    default_power_level: int | None = Field(
        None, ge=0, description="Power level of an action without one (None: L, full power)."
    )
    sinr_floor_db: float = Field(
        -30.0, description="Reported SINR never goes below this (dB); ours."
    )
    radio: RadioConfig = Field(DEFAULT_FIELD_RADIO, description="Physical layer.")
    minds: FieldMinds = Field(
        default_factory=FieldMinds,
        description="How the robots think (layers, utilities, battery rules, learners); "
        "the world itself does not read it.",
    )

    @field_validator("radio", mode="before")
    @classmethod
    def _onto_default_radio(cls, value: Any) -> Any:
        """A radio table changes only the fields it names of DEFAULT_FIELD_RADIO."""
        if isinstance(value, Mapping):
            return {**DEFAULT_FIELD_RADIO.model_dump(), **value}
        return value

    @model_validator(mode="after")
    def _consistent(self) -> FieldConfig:
        names = [t.name for t in self.tasks]
        if not names:
            raise ValueError("tasks: the pipeline needs at least one task")
        if len(set(names)) != len(names):
            raise ValueError("tasks: task names must be unique")
        for before, after in self.edges:
            for name in (before, after):
                if name not in names:
                    raise ValueError(f"edges: {name!r} is not a task")
            if before == after:
                raise ValueError(f"edges: {before!r} cannot precede itself")
        graph = self.pipeline()
        if not nx.is_directed_acyclic_graph(graph):
            cycle = " -> ".join(a for a, _ in nx.find_cycle(graph))
            raise ValueError(f"edges: the task pipeline has a cycle ({cycle})")
        if self.rock_fraction + self.tree_fraction >= 0.5:
            raise ValueError("rock_fraction: rocks and trees must leave most cells workable")
        cells = self.rows * self.cols
        blocked = round(self.rock_fraction * cells) + round(self.tree_fraction * cells)
        if blocked + self.chargers + self.n_robots > cells:
            raise ValueError(f"tasks: {self.n_robots} robots do not fit the field's free cells")
        if self.default_power_level is not None and self.default_power_level > self.power_levels:
            raise ValueError(f"default_power_level: must lie in 0..{self.power_levels}")
        if (
            self.reposition_reach_m is not None
            and self.reposition_reach_m >= min(self.cell_size_m) / 2
        ):
            half = min(self.cell_size_m) / 2
            raise ValueError(
                f"reposition_reach_m: must lie below half a cell ({half:g} m), so that a "
                "robot stays in its cell"
            )
        if self.slot_duration_s is None and self.radio.robot_speed_mps <= 0:
            raise ValueError("slot_duration_s: needed when radio.robot_speed_mps is 0")
        return self

    # --- derived ----------------------------------------------------------------------------
    def pipeline(self) -> nx.DiGraph:
        """The task DAG: nodes are task names (with their TaskSpec as ``spec``)."""
        graph = nx.DiGraph()
        for task in self.tasks:
            graph.add_node(task.name, spec=task)
        graph.add_edges_from(self.edges)
        return graph

    @property
    def task_names(self) -> tuple[str, ...]:
        return tuple(t.name for t in self.tasks)

    @property
    def n_robots(self) -> int:
        return sum(t.robots for t in self.tasks)

    @property
    def cell_m(self) -> float:
        """Side of one cell (m); rows and columns share it when the grid is square."""
        return self.size_m / max(self.rows, self.cols)

    @property
    def cell_size_m(self) -> tuple[float, float]:
        """(height, width) of a cell in metres."""
        return self.size_m / self.rows, self.size_m / self.cols

    @property
    def slot_s(self) -> float:
        if self.slot_duration_s is not None:
            return self.slot_duration_s
        return min(self.cell_size_m) / self.radio.robot_speed_mps

    @property
    def bits_per_slot(self) -> int:
        """Bits a sender streams in one slot (whole packets at the link rate)."""
        packets = max(int(self.slot_s * self.radio.bit_rate_bps // self.radio.packet_bits), 1)
        return packets * self.radio.packet_bits

    @property
    def reach_m(self) -> float:
        """How far a robot may reposition from its cell's centre (m, each axis)."""
        if self.reposition_reach_m is not None:
            return self.reposition_reach_m
        half = min(self.cell_size_m) / 2
        return max(np.ceil(half / self.reposition_m - 1.0), 0.0) * self.reposition_m

    def links(self) -> tuple[FieldLink, ...]:
        """The pipeline's radio links (:func:`~fungus_world.field.links.pipeline_links`)."""
        index = {name: i for i, name in enumerate(self.task_names)}
        edges = [(index[a], index[b]) for a, b in self.edges]
        return pipeline_links([t.robots for t in self.tasks], edges)

    @property
    def full_slot_energy_j(self) -> float:
        """E_slot: what a slot of streaming at full power costs (amplifier + circuit)."""
        radio = self.radio
        if self.transmission == "packet":
            return float(slot_transmit_energy_j(radio, radio.max_tx_power_dbm))
        return float(
            transmit_energy_j(
                radio.max_tx_power_dbm,
                self.slot_s,
                radio.pa_efficiency,
                radio.circuit_power_w,
                self.slot_s,
            )
        )

    @property
    def move_energy_j(self) -> float:
        """E_move: one move of the receiver's mobility mode (a repositioning step, or a
        task cell)."""
        if self.minds.mobility == "reposition":
            return float(move_energy_j(self.radio, self.reposition_m))
        return float(move_energy_j(self.radio, min(self.cell_size_m)))

    @property
    def amplifier_slot_energy_j(self) -> float:
        """E_PA: what the amplifier draws in a slot at full power (P_max T / eta)."""
        radio = self.radio
        airtime = radio.packet_airtime_s if self.transmission == "packet" else self.slot_s
        return float(transmit_energy_j(radio.max_tx_power_dbm, airtime, radio.pa_efficiency))

    @property
    def move_cost_db(self) -> float:
        """D_S: ``minds.move_cost_db``, else E_move / (E_PA ln(10) / 10)."""
        if self.minds.move_cost_db is not None:
            return self.minds.move_cost_db
        return self.move_energy_j / (self.amplifier_slot_energy_j * np.log(10.0) / 10.0)

    @property
    def power_cost_mbps(self) -> float:
        """D_U': ``minds.power_cost_mbps``, else R * (E_PA / L) / E_slot."""
        if self.minds.power_cost_mbps is not None:
            return self.minds.power_cost_mbps
        rate = self.radio.bit_rate_bps / 1e6
        return rate * self.amplifier_slot_energy_j / self.power_levels / self.full_slot_energy_j

    @property
    def resolved_minds(self) -> FieldMinds:
        """``minds`` with D_S and D_U' filled in from this field's energies."""
        return self.minds.model_copy(
            update={"move_cost_db": self.move_cost_db, "power_cost_mbps": self.power_cost_mbps}
        )

    @property
    def power_levels(self) -> int:
        """L: transmit power levels are 0..L."""
        return self.radio.n_power_levels

    @property
    def power_level(self) -> int:
        """Level used for an action without one."""
        return self.power_levels if self.default_power_level is None else self.default_power_level

    def updated(self, **changes: Any) -> FieldConfig:
        """A validated copy with ``changes``."""
        return type(self)(**{**self.model_dump(), **changes})

    # --- loading ----------------------------------------------------------------------------


def duration_slots(spec: TaskSpec, moisture: Any, slope: Any) -> np.ndarray:
    """Slots ``spec`` takes on cells of ``moisture`` and ``slope`` (arrays or numbers)."""
    factor = (1.0 + spec.moisture_factor * (np.asarray(moisture) - 0.5)) * (
        1.0 + spec.slope_factor * np.asarray(slope)
    )
    return np.maximum(1, np.round(spec.base_slots * factor)).astype(np.int64)
