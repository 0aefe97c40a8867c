"""Energy thresholds choose the dominant desire; utility chooses within and between them."""

from __future__ import annotations

import pytest

from smca.deliberative import BDIParameters, Beliefs
from smca.deliberative.desires import choose_desire
from smca.deliberative.utility import Option
from smca.testing import percept_from_rows


def option(kind: str | None, utility: float, target=(1, 1)) -> Option:
    return Option("any", kind, target, ((0, 0), target), 0.0, 1.0, 0.0, utility)


def body(energy: float = 50.0, diseased: bool = False) -> Beliefs:
    beliefs = Beliefs()
    beliefs.revise(percept_from_rows(["@"], energy=energy, diseased=diseased))
    return beliefs


def search(**utilities):
    """A stand-in for ``Deliberation.best``: the best of the given kinds' utilities."""

    def best(kinds):
        known = [option(kind, utilities[kind]) for kind in kinds if kind in utilities]
        return max(known, key=lambda o: o.utility, default=None)

    return best


PARAMS = BDIParameters()


def test_diseased_with_medicine_known_cures_whatever_else_is_known():
    choice = choose_desire(body(20.0, True), search(medicine=-5, standard_fungus=9), PARAMS)
    assert (choice.desire, choice.option.kind, choice.why) == ("cure", "medicine", "diseased")


def test_diseased_without_medicine_explores_for_it_unless_starving_with_food_known():
    assert choose_desire(body(50.0, True), search(ore=9), PARAMS).desire == "cure"
    assert choose_desire(body(50.0, True), search(ore=9), PARAMS).option is None
    hungry = choose_desire(body(20.0, True), search(small_fungus=2), PARAMS)
    assert hungry.desire == "eat" and hungry.option.kind == "small_fungus"


def test_hungry_eats_standard_before_small_if_it_is_worth_the_walk():
    best = search(standard_fungus=1.0, small_fungus=4.0, golden_ore=30.0)
    choice = choose_desire(body(24.0), best, PARAMS)
    assert (choice.desire, choice.option.kind) == ("eat", "standard_fungus")
    assert choice.why == "hungry (energy 24 < 30)"
    far_standard = choose_desire(body(24.0), search(standard_fungus=-3, small_fungus=2), PARAMS)
    assert far_standard.option.kind == "small_fungus"
    only_bad_deals = choose_desire(body(24.0), search(standard_fungus=-3, small_fungus=-1), PARAMS)
    assert only_bad_deals.option.kind == "small_fungus"  # the best food there is


def test_hungry_without_good_food_explores_when_new_ground_is_worth_more():
    explore = lambda desire: option(None, 4.0)  # noqa: E731
    choice = choose_desire(body(24.0), search(small_fungus=-6), PARAMS, explore)
    assert choice.desire == "eat" and choice.option is None  # eat, by looking for food


def test_high_energy_collects_the_best_resource_and_ignores_food():
    best = search(standard_fungus=50, ore=1, crystal=6, golden_ore=5)
    choice = choose_desire(body(60.0), best, PARAMS)
    assert (choice.desire, choice.option.kind) == ("collect_crystal", "crystal")


def test_between_the_thresholds_the_best_utility_wins_over_all_options():
    best = search(standard_fungus=7, ore=1, golden_ore=5)
    assert choose_desire(body(45.0), best, PARAMS).desire == "eat"
    best = search(standard_fungus=7, ore=1, golden_ore=12)
    assert choose_desire(body(45.0), best, PARAMS).desire == "collect_golden_ore"


@pytest.mark.parametrize("energy", [45.0, 80.0])
def test_exploring_wins_when_known_options_are_worth_less(energy):
    explore = lambda desire: option(None, 5.0, target=(4, 4))  # noqa: E731
    choice = choose_desire(body(energy), search(standard_fungus=2, ore=-1), PARAMS, explore)
    assert choice.desire == "explore" and choice.option.target == (4, 4)
    nothing = choose_desire(body(energy), search(), PARAMS)
    assert nothing.desire == "explore" and nothing.option is None


def test_thresholds_are_parameters():
    best = search(standard_fungus=1, ore=3)
    assert choose_desire(body(35.0), best, PARAMS).desire == "collect_ore"
    assert choose_desire(body(35.0), best, BDIParameters(e_low=40)).desire == "eat"
    assert choose_desire(body(35.0), best, BDIParameters(e_high=35)).desire == "collect_ore"
