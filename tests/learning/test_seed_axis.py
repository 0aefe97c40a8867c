"""The seed-axis helpers every stacked learner shares."""

import numpy as np
import pytest

from smca.learning.stacked.seed_axis import active_seeds, explore, taken_actions


def test_active_seeds_selects_the_mask_and_checks_its_shape() -> None:
    every = np.arange(4)
    assert active_seeds(None, every) is every
    assert active_seeds([True, False, False, True], every).tolist() == [0, 3]
    with pytest.raises(ValueError, match=r"active has shape \(3,\), expected \(4,\)"):
        active_seeds([True, False, True], every)


def test_taken_actions_names_the_first_seed_out_of_range() -> None:
    seeds = np.array([0, 2])
    assert taken_actions([1, 9, 0], seeds, 3, 2).tolist() == [1, 0]  # seed 1 is not asked
    with pytest.raises(ValueError, match="action 5 of seed index 2 outside 0..1"):
        taken_actions([1, 0, 5], seeds, 3, 2)
    with pytest.raises(ValueError, match=r"actions of shape \(2,\), expected \(3,\)"):
        taken_actions([1, 0], seeds, 3, 2)


def test_explore_draws_as_each_seed_alone_would() -> None:
    rngs = [np.random.default_rng(s) for s in range(3)]
    alone = [np.random.default_rng(s) for s in range(3)]
    actions = np.full(3, -1)
    greedy = explore(rngs, [0, 1, 2], [1.0, 0.0, 1.0], 5, actions)
    assert greedy.tolist() == [1]  # epsilon 0 never explores, epsilon 1 always does
    for i in (0, 2):
        alone[i].random()
        assert actions[i] == alone[i].integers(5)
    alone[1].random()
    assert rngs[1].random() == alone[1].random()  # the greedy seed drew one number only
    assert actions[1] == -1
