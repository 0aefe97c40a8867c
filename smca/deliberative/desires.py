"""Desires (survive by eating, cure, collect, explore) and which one dominates.

Energy thresholds choose the dominant desire (notes, section 5; values ours):

1. diseased -> **cure**, with the best-utility medicine known; with none known, explore
   for one (unless also hungry with food known: then eat first, so the robot does not
   starve while it searches);
2. energy < ``e_low`` -> **eat**: standard fungus before small (each only if it is worth
   the walk, ``utility > 0``; else the best food there is), never bad fungus;
3. energy >= ``e_high`` -> **collect** the best-utility resource;
4. otherwise the best utility over every option, food and resources alike.

Exploring new ground competes with the known options on utility (it is worth
``explore_value``); with no option for the dominant desire the robot explores for one.
The option searches are passed in (``best(kinds)``, ``explore(desire)``), so this
module only decides.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from smca.deliberative.beliefs import Beliefs
from smca.deliberative.parameters import BDIParameters
from smca.deliberative.utility import Option

FOOD: tuple[str, ...] = ("standard_fungus", "small_fungus")
"""Edible kinds, the better first. Bad fungus is never food."""
CURE: tuple[str, ...] = ("medicine",)

EAT, HEAL, EXPLORE = "eat", "cure", "explore"


def collect_desire(kind: str) -> str:
    """The desire that collecting ``kind`` satisfies: ``collect_<kind>``."""
    return f"collect_{kind}"


def desire_of(kind: str) -> str:
    """The desire an item of ``kind`` satisfies."""
    if kind in FOOD:
        return EAT
    if kind in CURE:
        return HEAL
    return collect_desire(kind)


def desire_kinds(desire: str, params: BDIParameters) -> tuple[str, ...]:
    """The item kinds that satisfy ``desire`` (none for exploring)."""
    if desire == EAT:
        return FOOD
    if desire == HEAL:
        return CURE
    if desire.startswith("collect_"):
        return (desire.removeprefix("collect_"),)
    return ()


def collectables(params: BDIParameters) -> tuple[str, ...]:
    """The kinds the collect desires are about: every kind with a score value."""
    return tuple(params.score_values)


@dataclass(frozen=True, slots=True)
class DesireChoice:
    """The dominant desire this cycle, the option chosen for it (if any) and why."""

    desire: str
    option: Option | None
    why: str

    def describe(self) -> str:
        if self.option is None:
            return f"{self.why}: nothing known, explore"
        return f"{self.why}: {self.option.describe()}"


BestOption = Callable[[Sequence[str]], Option | None]
"""``best(kinds)``: the best-utility reachable option among items of ``kinds``."""
ExploreOption = Callable[[str], Option | None]
"""``explore(desire)``: the option of looking for new ground on behalf of ``desire``."""


def best_food(best: BestOption, hungry: bool) -> Option | None:
    """Standard fungus before small when hungry, if worth the walk; else the best food."""
    if hungry:
        for kind in FOOD:
            option = best((kind,))
            if option is not None and option.utility > 0:
                return option
    return best(FOOD)


def _explore_pays(option: Option | None, exploring: Option | None) -> bool:
    return exploring is not None and (option is None or exploring.utility > option.utility)


def explore_ceiling(params: BDIParameters) -> float:
    """The most exploring can be worth: ``explore_value`` less one step of path, no risk.

    An option worth at least this needs no frontier search to beat exploring."""
    return params.explore_value - params.path_cost


def choose_desire(
    beliefs: Beliefs,
    best: BestOption,
    params: BDIParameters,
    explore: ExploreOption | None = None,
) -> DesireChoice:
    """The dominant desire for the body's state and the options known.

    With ``explore`` given, exploring competes with the known options on utility
    (except for a sick robot that knows a medicine, or a hungry one that knows food
    worth the walk): a far item may be worth less than new ground.
    """
    energy = beliefs.energy
    hungry = energy < params.e_low
    explore = explore if explore is not None else (lambda desire: None)
    if beliefs.diseased:
        medicine = best(CURE)
        if medicine is not None:
            return DesireChoice(HEAL, medicine, "diseased")
        if hungry:
            food = best_food(best, hungry=True)
            if food is not None:
                why = f"diseased, no medicine known, hungry (energy {energy:g} < {params.e_low:g})"
                return DesireChoice(EAT, food, why)
        return DesireChoice(HEAL, None, "diseased")
    if hungry:
        why = f"hungry (energy {energy:g} < {params.e_low:g})"
        food = best_food(best, hungry=True)
        if food is not None and food.utility > 0:
            return DesireChoice(EAT, food, why)
        if _explore_pays(food, explore(EAT)):
            return DesireChoice(EAT, None, why)
        return DesireChoice(EAT, food, why)
    if energy >= params.e_high:
        option = best(collectables(params))
        why = f"energy {energy:g} >= {params.e_high:g}, collect"
    else:
        option = best(FOOD + collectables(params))
        why = f"energy {energy:g} between {params.e_low:g} and {params.e_high:g}, best utility"
    if option is not None and option.utility >= explore_ceiling(params):
        return DesireChoice(desire_of(option.kind or ""), option, why)
    exploring = explore(EXPLORE)
    if option is None or _explore_pays(option, exploring):
        return DesireChoice(EXPLORE, exploring, why)
    return DesireChoice(desire_of(option.kind or ""), option, why)
