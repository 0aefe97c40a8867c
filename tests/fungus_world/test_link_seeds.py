"""Many seeds of a link arm as one batch: each seed's result is its own run_link's."""

from __future__ import annotations

import numpy as np
import pytest

from fungus_world.link import ARMS, SLOT_ARRAYS, LinkConfig, run_link, run_link_seeds

SHORT = LinkConfig(slots=12)
SEEDS = [3, 11, 40]


def assert_same_run(batched, single) -> None:
    """The same decisions, counts and floats, bit for bit, and the same learners."""
    assert (batched.seed, batched.arm, batched.policy) == (single.seed, single.arm, single.policy)
    for name in SLOT_ARRAYS:
        np.testing.assert_array_equal(getattr(batched, name), getattr(single, name), err_msg=name)
    np.testing.assert_array_equal(batched.memory_bytes_a, single.memory_bytes_a)
    np.testing.assert_array_equal(batched.memory_bytes_b, single.memory_bytes_b)
    if single.interferer_levels is None:
        assert batched.interferer_levels is None
    else:
        np.testing.assert_array_equal(batched.interferer_levels, single.interferer_levels)
    mine, theirs = batched.summary(), single.summary()
    mine.pop("wall_time_s", None), theirs.pop("wall_time_s", None)
    assert mine == theirs
    for learner, twin in zip(batched.learners, single.learners, strict=True):
        assert (learner is None) == (twin is None)
        if learner is not None:
            assert type(learner) is type(twin)
            assert learner.memory_bytes() == twin.memory_bytes()
            probe = np.array([-70.0, 4.0])
            np.testing.assert_array_equal(learner.q_values(probe), twin.q_values(probe))


def check(config: LinkConfig, arm: str, seeds=SEEDS, iterations: int = 2) -> None:
    batched = run_link_seeds(config, arm, seeds, iterations)
    assert [r.seed for r in batched] == list(seeds)
    for result, seed in zip(batched, seeds, strict=True):
        assert_same_run(result, run_link(config, arm, seed, iterations))


@pytest.mark.parametrize("arm", ARMS)
def test_every_arm_of_the_paper_preset_is_each_seeds_own_run(arm):
    check(SHORT, arm)


@pytest.mark.parametrize("arm", ["madqrl", "qlearning-compact", "random", "oracle"])
def test_the_tuned_preset_is_each_seeds_own_run(arm):
    """Adam, minibatches after a warm-up, a ring E, silence as a level, the SINR utility."""
    check(LinkConfig.preset("tuned", {"slots": 20}), arm, iterations=2)  # learns from 32


@pytest.mark.parametrize("arm", ["madqrl", "qlearning", "full-power"])
def test_adaptive_interferers_roaming_and_fresh_placements(arm):
    cfg = LinkConfig(
        slots=10,
        interferer="adaptive",
        interferers=3,
        interferer_placement="per_iteration",
        roam_radius_m=40.0,
    )
    check(cfg, arm, seeds=[2, 9], iterations=3)


def test_a_batch_of_one_seed():
    check(SHORT, "madqrl", seeds=[17], iterations=2)


def test_the_batch_order_does_not_matter():
    """A seed's run does not depend on the seeds beside it."""
    alone = run_link_seeds(SHORT, "qlearning", [11], 2)[0]
    among = run_link_seeds(SHORT, "qlearning", [40, 11, 3], 2)[1]
    assert_same_run(among, alone)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="at least one seed"):
        run_link_seeds(SHORT, "madqrl", [], 1)
    with pytest.raises(ValueError, match="iterations must be >= 1"):
        run_link_seeds(SHORT, "madqrl", [0], 0)
    with pytest.raises(ValueError, match="unknown arm"):
        run_link_seeds(SHORT, "sarsa", [0], 1)
    with pytest.raises(ValueError, match="no CUDA|cpu' or 'cuda"):
        run_link_seeds(SHORT, "madqrl", [0], 1, device="tpu")
