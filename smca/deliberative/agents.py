"""The BDI agents: one per desire, each running the shared BDI cycle through the lower layers.

Each cycle a BDI agent (1) revises the shared beliefs (in ``perceive``, so they stay
current even in cycles a higher layer skips this one), (2-3) asks the shared
deliberation for the options and the dominant desire (see
:mod:`smca.deliberative.deliberation`), (4) reconsiders the committed intention and
plans a new one with A* if it was dropped, and (5) executes one step of it *through
the society*: with the target in view it hands control to the matching reactive agent
(``seek_ore``...); with the target remembered but out of view it follows its A* path by
handing control to the reflexive mover for that step relative to the heading
(``move_forward_right``...).

On its own initiative an agent acts only when its desire is the dominant one; chosen
by a higher layer (metacontrol) it pursues its desire whatever the energy says.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import ClassVar

from smca.core import Agent, MindState, Move, Percept, Proposal
from smca.deliberative.beliefs import Cell, current_beliefs
from smca.deliberative.deliberation import Deliberation, deliberate
from smca.deliberative.desires import (
    EAT,
    EXPLORE,
    HEAL,
    DesireChoice,
    best_food,
    collect_desire,
    desire_kinds,
)
from smca.deliberative.intentions import (
    DONE,
    Intention,
    commit,
    current_intention,
    drop,
    replan,
)
from smca.deliberative.parameters import PARAMETER_NAMES, BDIParameters
from smca.deliberative.planning import planning_bytes
from smca.reactive.pathing import path_map
from smca.reflexive.base import RELATIVE

MOVERS: dict[int, str] = {turn: f"move_{direction}" for direction, turn in RELATIVE.items()}
"""Clockwise turn from the heading (eighths) -> the reflexive mover that steps that way."""


HARM_AVOIDER = "avoid_harm"
"""The reactive agent whose rule (keep off bad fungus) every BDI step obeys: the BDI
agents dominate it, and add their ``impassable`` kinds to the cycle's avoid set
themselves, since a step they delegate to a mover skips the reactive layer."""


def mover_for(heading: Move, move: Move) -> str:
    """The reflexive mover that makes compass ``move`` given the robot's ``heading``."""
    heading = Move.N if heading is Move.STAY else heading
    return MOVERS[(move.value - heading.value) % 8]


def bdi_name(class_name: str) -> str:
    """Snake case that keeps acronyms whole: ``BDICollectOre`` -> ``bdi_collect_ore``."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", "_", class_name).lower()


class DeliberativeAgent(Agent):
    """Base of the BDI agents: pursues one desire through the reactive and reflexive layers.

    Args:
        name: defaults to the snake-cased class name (``bdi_eat``).
        params: the BDI parameters; agents built together should share one instance
            (as :func:`deliberative_agents` does) so they agree on the thresholds.
        dominates: defaults to the reactive seekers of its desire's kinds,
            ``avoid_harm`` and the eight reflexive movers (all in the standard society).

    Every field of :class:`BDIParameters` is tunable on every BDI agent
    (``mind.adjust("bdi_eat.e_low", 25)``); with a shared instance a change is seen by
    the whole society.
    """

    level: ClassVar[str] = "deliberative"
    tunable: ClassVar[tuple[str, ...]] = PARAMETER_NAMES
    desire: str = ""

    def __init__(
        self,
        name: str | None = None,
        *,
        params: BDIParameters | None = None,
        dominates: Sequence[str] | None = None,
    ) -> None:
        self.params = params if params is not None else BDIParameters()
        uses = [*self.seekers().values(), HARM_AVOIDER, *MOVERS.values()]
        super().__init__(
            name or bdi_name(type(self).__name__),
            dominates=uses if dominates is None else dominates,
        )

    def memory_estimate(self, rows: int, cols: int) -> dict[str, int]:
        """Bytes the mind's planning grid may take in a ``rows`` x ``cols`` world (the
        whole map plus ``margin`` on every side), by the parameter that sizes it."""
        return {"margin": planning_bytes(self.params, rows, cols)}

    # -- what this agent is about ----------------------------------------------------
    def kinds(self) -> tuple[str, ...]:
        """The item kinds that satisfy this agent's desire."""
        return desire_kinds(self.desire, self.params)

    def seekers(self) -> dict[str, str]:
        """Item kind -> the reactive agent that steers to it when it is in view."""
        return {kind: f"seek_{kind}" for kind in self.kinds()}

    def choose(self, bdi: Deliberation, state: MindState) -> DesireChoice | None:
        """What to pursue this cycle, or ``None`` to abstain."""
        choice = bdi.choice
        if choice.desire == self.desire:
            return choice
        if not state.delegated:
            return None
        return self.chosen_by(bdi, state.selected_by or "a higher layer")

    def chosen_by(self, bdi: Deliberation, selector: str) -> DesireChoice | None:
        """This agent's own choice when a higher layer selects it against the thresholds."""
        return DesireChoice(self.desire, bdi.best(self.kinds()), f"chosen by {selector}")

    # -- the BDI cycle ---------------------------------------------------------------
    def perceive(self, percept: Percept, state: MindState) -> None:
        """Revise the shared beliefs every cycle, even when a higher layer skips this one."""
        current_beliefs(percept, state)

    def propose(self, percept: Percept, state: MindState) -> Proposal | None:
        bdi = deliberate(percept, state, self.params)
        choice = self.choose(bdi, state)
        if choice is None:
            return None
        intention = current_intention(state)
        notes = ""
        if intention is not None:
            intention, notes = self.reconsider(intention, choice, bdi, state)
        if intention is None:
            intention = self.intend(choice, bdi)
            if intention is None:
                return None
            commit(state, intention)
        return self.execute(intention, choice, bdi, percept, state, notes)

    def reconsider(
        self, intention: Intention, choice: DesireChoice, bdi: Deliberation, state: MindState
    ) -> tuple[Intention | None, str]:
        """Keep, repair or drop the committed plan; returns it (or ``None``) and a note.

        Dropped when fulfilled, when the target is gone, when the plan is stale, when
        another desire dominates or when a better option wins (by ``switch_margin``, see
        :meth:`Deliberation.best`). A path left or blocked is replanned to the same
        target.
        """
        beliefs, params = bdi.beliefs, self.params
        done = intention.achieved(beliefs)
        if done is not None:
            drop(state, self.name, done, outcome=DONE)
            return None, ""
        option = choice.option
        problem = intention.path_problem(beliefs, params)
        exploring = intention.kind is None
        if gone := intention.gone(beliefs) or intention.stale(beliefs.cycle, params):
            why = gone
        elif intention.desire != choice.desire:
            why = f"{choice.desire.replace('_', ' ')} now dominant: {choice.why}"
        elif exploring and option is not None and option.kind is not None:
            why = f"found {option.describe()}"
            exploring = False  # worth telling: the search found something
        elif exploring:
            if problem is None:
                return intention, ""
            why = problem  # look elsewhere
        elif option is None:
            why = f"no path to {intention.target}"
        elif option.target != intention.target:
            why = f"better option: {option.describe()}"
        elif problem is None:
            return intention, ""
        else:
            repaired = replan(state, self.name, option, problem)
            quiet = problem.startswith("off the planned path")
            return repaired, "" if quiet else f"replanned ({problem}); "
        drop(state, self.name, why)
        return None, "" if exploring else f"reconsidered ({why}); "

    def intend(self, choice: DesireChoice, bdi: Deliberation) -> Intention | None:
        """Commit to the chosen option, or to exploring when there is none."""
        if choice.option is not None:
            return Intention(choice.option, self.name, bdi.beliefs.cycle)
        option = bdi.explore(self.desire)
        if option is None:
            return None
        return Intention(option, self.name, bdi.beliefs.cycle)

    def execute(
        self,
        intention: Intention,
        choice: DesireChoice,
        bdi: Deliberation,
        percept: Percept,
        state: MindState,
        notes: str,
    ) -> Proposal | None:
        """One step of the plan, handed to the reactive seeker or a reflexive mover."""
        beliefs, params = bdi.beliefs, self.params
        now = intention.as_option(beliefs, params)
        if intention.kind is None:
            head = (
                f"{choice.why}: explore toward {intention.target}, {now.steps} steps, "
                f"utility {now.utility:.1f}"
            )
            if self.kinds() and bdi.best(self.kinds()) is None:
                wanted = "/".join(k.replace("_", " ") for k in self.kinds())
                head += f" (no {wanted} known)"
        else:
            head = f"{choice.why}: {now.describe()}"
        kind = intention.kind
        if kind is not None and beliefs.in_view(intention.target):
            seeker = self.seekers().get(kind)
            if seeker in self._uses() and _seeker_agrees(
                percept, state, params, kind, intention.target
            ):
                return Proposal.select(seeker, f"{notes}{head}; in view, {seeker} steers")
        target = intention.next_cell(beliefs.position)
        if target is None:
            return None
        move = Move.from_offset(target[0] - beliefs.position[0], target[1] - beliefs.position[1])
        state.avoid |= set(params.impassable)
        where = "in view" if beliefs.in_view(intention.target) else "remembered, out of view"
        mover = mover_for(percept.heading, move)
        step = f"{where}, A* step {move.name}"
        if mover in self._uses():
            return Proposal.select(mover, f"{notes}{head}; {step} via {mover}")
        return Proposal.act(move, f"{notes}{head}; {step}")

    def _uses(self) -> tuple[str, ...]:
        return self.dominates if self.dominates is not None else ()


def _seeker_agrees(
    percept: Percept, state: MindState, params: BDIParameters, kind: str, target: Cell
) -> bool:
    """Whether the reactive seeker of ``kind`` would step toward ``target`` this cycle.

    The seeker heads for the *nearest* visible ``kind``; when another one is as near
    and it would turn that way, the plan's own step is taken instead, so the robot
    does not swing between two targets.
    """
    pm = path_map(percept, state, frozenset(params.impassable) - {kind})
    r = target[0] - percept.position[0] + percept.radius
    c = target[1] - percept.position[1] + percept.radius
    if pm.distance[r, c] <= 0:
        return False
    found = pm.nearest(percept.offsets_of(kind) + percept.radius)
    return found is not None and found[0].value == int(pm.first[r, c])


def _shared_parameter(name: str) -> property:
    def get(self: DeliberativeAgent):
        return getattr(self.params, name)

    def set_(self: DeliberativeAgent, value) -> None:
        setattr(self.params, name, value)

    return property(get, set_, doc=f"The BDI parameter ``{name}`` (see :class:`BDIParameters`).")


# Each BDI parameter is an attribute of every BDI agent, read from and written to its
# (shared) BDIParameters, so Mind.adjust("bdi_eat.e_low", 25) is validated there.
for _name in PARAMETER_NAMES:
    setattr(DeliberativeAgent, _name, _shared_parameter(_name))


class BDICure(DeliberativeAgent):
    """Cures the disease: plans to the best-utility medicine known, or explores for one."""

    desire = HEAL

    def chosen_by(self, bdi: Deliberation, selector: str) -> DesireChoice | None:
        if not bdi.beliefs.diseased:
            return None  # nothing to cure: abstain
        return super().chosen_by(bdi, selector)


class BDIEat(DeliberativeAgent):
    """Survives: eats standard fungus before small (never bad) when hungry, by utility else."""

    desire = EAT

    def chosen_by(self, bdi: Deliberation, selector: str) -> DesireChoice | None:
        hungry = bdi.beliefs.energy < self.params.e_low
        return DesireChoice(self.desire, best_food(bdi.best, hungry), f"chosen by {selector}")


class BDICollect(DeliberativeAgent):
    """Collects one resource kind: plans to the best-utility one known, or explores."""

    def __init__(self, kind: str, name: str | None = None, **kw) -> None:
        self.kind = kind
        self.desire = collect_desire(kind)
        super().__init__(name or f"bdi_{self.desire}", **kw)


class BDICollectOre(BDICollect):
    """Collects ore (score 1)."""

    def __init__(self, name: str | None = None, **kw) -> None:
        super().__init__("ore", name, **kw)


class BDICollectGoldenOre(BDICollect):
    """Collects golden ore (score 5)."""

    def __init__(self, name: str | None = None, **kw) -> None:
        super().__init__("golden_ore", name, **kw)


class BDICollectCrystal(BDICollect):
    """Collects crystal (score 3)."""

    def __init__(self, name: str | None = None, **kw) -> None:
        super().__init__("crystal", name, **kw)


class BDIExplore(DeliberativeAgent):
    """Explores when new ground is worth more than any known option, or none is known."""

    desire = EXPLORE

    def chosen_by(self, bdi: Deliberation, selector: str) -> DesireChoice | None:
        return DesireChoice(self.desire, None, f"chosen by {selector}")


def deliberative_agents(params: BDIParameters | None = None) -> list[Agent]:
    """The standard deliberative society in priority order, sharing one set of parameters."""
    shared = params if params is not None else BDIParameters()
    return [
        BDICure(params=shared),
        BDIEat(params=shared),
        BDICollectGoldenOre(params=shared),
        BDICollectCrystal(params=shared),
        BDICollectOre(params=shared),
        BDIExplore(params=shared),
    ]
