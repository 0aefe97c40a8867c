"""The artificial-economics filter: what an option is worth, net of getting there.

``U(option) = value(kind) - path_cost * path_length - risk``, all in energy units:
score items are converted by :attr:`BDIParameters.exchange_rate`, the path length is the
planner's cost (steps, dearer through unknown cells), and the risk counts the bad-fungus
cells next to the path and the age of the sighting (an old belief may be gone).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from smca.deliberative.beliefs import Beliefs, Cell
from smca.deliberative.parameters import BDIParameters


@dataclass(frozen=True, slots=True)
class Option:
    """One way to satisfy a desire: go to ``target`` along ``path`` for ``kind``.

    ``kind`` is ``None`` for exploration (the target is a place to look from).
    ``cost`` is the planner's path cost (at least the number of steps).
    """

    desire: str
    kind: str | None
    target: Cell
    path: tuple[Cell, ...]
    value: float
    cost: float
    risk: float
    utility: float

    @property
    def steps(self) -> int:
        return len(self.path) - 1

    def describe(self) -> str:
        what = self.kind.replace("_", " ") if self.kind else "frontier"
        return f"{what} at {self.target}, {self.steps} steps, utility {self.utility:.1f}"


def kind_value(kind: str, beliefs: Beliefs, params: BDIParameters) -> float:
    """What reaching ``kind`` is worth now, in energy units (0 = worthless now).

    Fungus is worth no more than the room left under the energy cap, and more the
    hungrier the robot is (``hunger_weight``: below ``e_high`` each missing unit of
    energy raises the worth of food); medicine is worth something only while
    diseased; kinds without a value are worth nothing.
    """
    base = params.value_scale(kind)
    if base is None or kind in params.impassable:
        return 0.0
    if kind == "medicine":
        return base if beliefs.diseased else 0.0
    if kind in params.energy_values:
        room = max(beliefs.energy_cap - beliefs.energy, 0.0) if beliefs.energy_cap > 0 else base
        hunger = max(params.e_high - beliefs.energy, 0.0) / params.e_high if params.e_high else 0.0
        return min(base, room) * (1.0 + params.hunger_weight * hunger)
    return base


def path_risk(path: Sequence[Cell], target: Cell, beliefs: Beliefs, params: BDIParameters) -> float:
    """Risk of a path: bad fungus next to the cells ahead (``path[1:]``), plus the age
    of the target's sighting."""
    near = sum(beliefs.count_near(kind, path[1:]) for kind in params.impassable)
    age = beliefs.age(target) or 0
    return params.bad_fungus_risk * near + params.age_risk * age


def utility(value: float, cost: float, risk: float, params: BDIParameters) -> float:
    """``value - path_cost * cost - risk``."""
    return value - params.path_cost * cost - risk


def upper_bound(kind: str, target: Cell, beliefs: Beliefs, params: BDIParameters) -> float:
    """The most ``target`` could be worth: a straight path (Chebyshev length), no bad fungus.

    No plan can do better, so options whose bound is below the best found need no plan.
    """
    distance = chebyshev(beliefs.position, target)
    age = beliefs.age(target) or 0
    return kind_value(kind, beliefs, params) - params.path_cost * distance - params.age_risk * age


def chebyshev(a: Cell, b: Cell) -> int:
    """Moves between two cells on an 8-connected grid with no obstacles."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def rank(options: Sequence[Option]) -> list[Option]:
    """Options best first (ties: the shorter path first)."""
    return sorted(options, key=lambda o: (-o.utility, o.steps))
