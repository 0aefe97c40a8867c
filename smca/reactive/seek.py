"""Task agents that each steer toward the nearest visible cell of their target kinds."""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

from smca.core import Agent, MindState, Percept, Proposal, only_when_selected
from smca.core.tunable import KindNames, NonNegativeFloat, Tunable
from smca.reactive.pathing import path_map


class ReactiveAgent(Agent):
    """Base of the reactive layer's agents."""

    level: ClassVar[str] = "reactive"


DRIVES: tuple[str, ...] = ("always", "hungry", "diseased")
"""When a seeker acts on its own initiative: always, when energy <= ``hungry_below``, or
when diseased."""


class SeekKind(ReactiveAgent):
    """Steers toward the nearest reachable visible cell of one of ``kinds``.

    It never plans a path through cells of the ``avoid`` kinds, and the reflexive guard
    treats them as blocked for the cycle. On its own initiative it acts only when its
    ``drive`` (one of :data:`DRIVES`) is active, which :meth:`wants` reads; chosen by a
    higher layer it always tries. With no target in view it abstains and the reflexive
    layer wanders.
    """

    kinds: ClassVar[tuple[str, ...]] = ()
    drive: str = "always"
    tunable: ClassVar[tuple[str, ...]] = ("avoid",)
    avoid = Tunable(KindNames)

    def __init__(
        self,
        name: str | None = None,
        *,
        kinds: Sequence[str] | None = None,
        avoid: Sequence[str] = ("bad_fungus",),
        drive: str | None = None,
        hungry_below: float = 60.0,
        **kw,
    ) -> None:
        super().__init__(name, **kw)
        if kinds is not None:
            self.kinds = tuple(kinds)
        if not self.kinds:
            raise ValueError(f"{type(self).__name__} needs at least one target kind")
        if drive is not None:
            self.drive = drive
        if self.drive not in DRIVES:
            raise ValueError(f"drive must be one of {', '.join(DRIVES)}, not {self.drive!r}")
        self.avoid = avoid
        self.hungry_below = hungry_below

    def wants(self, percept: Percept, state: MindState) -> bool:
        """Whether this agent's drive is active when nobody above chose it."""
        drive = self.drive
        if drive == "always":
            return True
        if drive == "hungry":
            return percept.energy <= self.hungry_below
        return percept.diseased

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        if not state.delegated and not self.wants(percept, state):
            return None
        kinds = self.kinds
        if len(kinds) == 1:  # the usual case, and cheap: counts are shared by every agent
            if not percept.count(kinds[0]):
                return None
            seen: Sequence[str] = kinds
        else:
            seen = [kind for kind in kinds if percept.count(kind)]
            if not seen:
                return None
        avoid = frozenset(self.avoid) - frozenset(self.kinds)
        window = percept.window.reshape(-1)
        cells = [
            cell for kind in seen for cell in (window == percept.code(kind)).nonzero()[0].tolist()
        ]
        found = path_map(percept, state, avoid).nearest_flat(cells)
        if found is None:
            return None
        move, steps = found
        state.avoid |= avoid
        return Proposal.act(move, f"nearest {'/'.join(self.kinds)} {steps} steps away")


class SeekStandardFungus(SeekKind):
    """Eats standard fungus when hungry (energy at or below ``hungry_below``)."""

    kinds = ("standard_fungus",)
    drive = "hungry"
    tunable = ("avoid", "hungry_below")
    hungry_below = Tunable(NonNegativeFloat)


class SeekSmallFungus(SeekStandardFungus):
    """Eats small fungus when hungry (energy at or below ``hungry_below``)."""

    kinds = ("small_fungus",)


class SeekMedicine(SeekKind):
    """Takes medicine when diseased."""

    kinds = ("medicine",)
    drive = "diseased"


class SeekOre(SeekKind):
    """Collects ore."""

    kinds = ("ore",)


class SeekGoldenOre(SeekKind):
    """Collects golden ore."""

    kinds = ("golden_ore",)


class SeekCrystal(SeekKind):
    """Collects crystal."""

    kinds = ("crystal",)


class AvoidHarm(ReactiveAgent):
    """Keeps every step of the cycle off harmful kinds (bad fungus), whoever moves.

    It never acts itself: each cycle it adds ``kinds`` to the avoid set, so every step,
    chosen by any layer, goes around them.
    """

    tunable: ClassVar[tuple[str, ...]] = ("kinds",)
    kinds = Tunable(KindNames)

    def __init__(self, name: str | None = None, *, kinds: Sequence[str] = ("bad_fungus",), **kw):
        super().__init__(name, **kw)
        self.kinds = kinds

    def perceive(self, percept: Percept, state: MindState) -> None:
        state.avoid.update(self.kinds)

    @only_when_selected
    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        return None


def reactive_agents() -> list[Agent]:
    """The standard reactive society, in priority order: avoid harm, cure, eat, then
    collect by value."""
    return [
        AvoidHarm(),
        SeekMedicine(),
        SeekStandardFungus(),
        SeekSmallFungus(),
        SeekGoldenOre(),
        SeekCrystal(),
        SeekOre(),
    ]
