"""The link scenario: config, the slot mechanics, determinism, summaries, and that both
learners demonstrably learn."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fungus_world import ConfigError
from fungus_world.link import (
    SLOT_ARRAYS,
    LinkConfig,
    LinkScenario,
    default_learner_config,
    default_quantiser,
    run_link,
)
from smca.learning import MADQRLConfig, TabularQConfig

SHORT = LinkConfig(slots=40)


def _error(call) -> str:
    with pytest.raises(ConfigError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


# --- config -----------------------------------------------------------------------------


def test_defaults_and_derived_quantities():
    cfg = LinkConfig()
    assert cfg.field_size_m == 1000 and cfg.slots == 200 and cfg.moves == 8
    assert cfg.power_levels == cfg.radio.n_power_levels == 10
    assert cfg.power_cost_db * cfg.power_levels == pytest.approx(5.0)  # D_U L in 5..10 dB
    assert cfg.slot_s == pytest.approx(cfg.step_length_m / cfg.radio.robot_speed_mps)
    assert cfg.bits_per_slot == int(cfg.slot_s * 3e6 // 8000) * 8000
    q = default_quantiser()
    assert (q.low, q.high, q.bins) == ([-100.0, -10.0], [-40.0, 30.0], [30, 20])


def test_default_learner_configs_are_sized_for_the_robots():
    a = LinkConfig().learner_config("a", "qlearning", seed=3)
    b = LinkConfig().learner_config("b", "madqrl", seed=4)
    assert isinstance(a, TabularQConfig) and a.n_actions == 11 and a.seed == 3
    assert a.quantiser == default_quantiser()
    assert isinstance(b, MADQRLConfig) and b.n_actions == 9 and b.seed == 4
    assert b.sequence_length == 35 and b.grid_side == 6  # the paper's 6 x 6 state image
    changed = default_learner_config("madqrl", 5, 0, batch_size=8, epsilon={"end": 0.1})
    assert changed.batch_size == 8 and changed.epsilon.end == 0.1
    assert changed.epsilon.start == b.epsilon.start
    with pytest.raises(ValueError, match="set by the scenario"):
        default_learner_config("qlearning", 5, 0, n_actions=3)


def test_config_errors_are_one_line_and_name_the_field(tmp_path):
    assert _error(lambda: LinkConfig(slots=0)).startswith("slots: Input should be greater")
    assert "start_distance_m" in _error(lambda: LinkConfig(start_distance_m=(400, 300)))
    message = _error(lambda: LinkConfig(learner_b={"madqrl": {"batch": 3}}))
    assert message == "learner_b.madqrl: batch: Extra inputs are not permitted"
    path = tmp_path / "link.toml"
    path.write_text(
        "slots = 50\nmove_cost_db = 3.0\n\n[radio]\nn_power_levels = 5\n\n"
        "[learner_a.qlearning]\nalpha = 0.2\n"
    )
    cfg = LinkConfig.from_file(path)
    assert cfg.slots == 50 and cfg.power_levels == 5 and cfg.radio.slot_duration_s == 10.0
    assert cfg.learner_config("a", "qlearning", 0).alpha == 0.2
    assert LinkConfig.from_mapping(json.loads(cfg.model_dump_json())) == cfg
    path.write_text("slots = -1\n")
    assert _error(lambda: LinkConfig.from_file(path)).startswith(f"{path}: slots:")


# --- one run ----------------------------------------------------------------------------


def test_a_run_records_every_slot_and_sums_its_summaries():
    result = run_link(SHORT, "qlearning", seed=1, iterations=3)
    assert result.iterations == 3 and result.slots == 40
    for name in SLOT_ARRAYS:
        assert getattr(result, name).shape == (3, 40)
    s = result.summary()
    bits, tx, motion = (
        result.delivered_bits.sum(),
        result.transmit_energy_j.sum(),
        result.motion_energy_j.sum(),
    )
    assert s["delivered_bits"] == pytest.approx(bits)
    assert s["energy_j"] == pytest.approx(tx + motion)
    assert s["bits_per_joule"] == pytest.approx(bits / (tx + motion))  # sum / sum
    assert s["success_rate"] == pytest.approx(result.delivered.mean())
    assert s["mean_utility_a"] == pytest.approx(result.utility_a.mean())
    assert s["learner_memory_bytes"] == s["learner_memory_bytes_a"] + s["learner_memory_bytes_b"]
    assert s["learner_memory_bytes_a"] == 600 * 11 * 4  # dense float32 table
    rows = result.iteration_summaries()
    assert [r["iteration"] for r in rows] == [1, 2, 3]
    assert sum(r["delivered_bits"] for r in rows) == pytest.approx(bits)
    assert all(isinstance(v, (int, float, str)) for v in s.values())


def test_utilities_and_energies_follow_the_slot_rules():
    cfg = SHORT
    result = run_link(cfg, "qlearning", seed=2, iterations=2, policy="random")
    level, move = result.power_level, result.move
    np.testing.assert_allclose(result.utility_a, result.sinr_db - cfg.power_cost_db * level)
    np.testing.assert_allclose(result.utility_b, result.sinr_db - cfg.move_cost_db * (move != 0))
    assert np.all(result.sinr_db >= cfg.sinr_floor_db)
    silent = level == 0
    assert np.all(result.sinr_db[silent] == cfg.sinr_floor_db)
    assert not result.delivered[silent].any() and np.all(result.transmit_energy_j[silent] == 0)
    moving_cost = float(np.unique(result.motion_energy_j[move != 0])[0])
    assert moving_cost == pytest.approx(7.69 * cfg.step_length_m)  # (kappa1 v + kappa2) t
    full = cfg.radio.circuit_power_w * cfg.slot_s + 0.1 * cfg.slot_s / cfg.radio.pa_efficiency
    assert result.transmit_energy_j[level == 10] == pytest.approx(full)
    assert 0 < np.max(result.delivered_bits) <= cfg.bits_per_slot
    assert result.memory_bytes_a.tolist() == [0, 0]


def test_b_stays_inside_the_field_and_its_roam_radius():
    a, b = np.array([5.0, 5.0]), np.array([5.0, 60.0])
    for roam, most in ((None, np.hypot(1000, 1000)), (30.0, 55.0 + 30.0)):
        cfg = LinkConfig(slots=300, step_length_m=25.0, roam_radius_m=roam)
        scenario = LinkScenario(cfg, "qlearning", seed=0, policy="random")
        scenario._place = lambda: (a, b, np.zeros((2, 2)))
        scenario.run_iteration()
        result = scenario.result()
        assert result.distance_m.max() <= most + 1e-9
        assert (result.move == 0).mean() > 1 / 9  # refused moves leave B where it was
        assert np.all(result.motion_energy_j[result.move == 0] == 0)


def test_same_seed_same_run_other_seed_other_run():
    a = run_link(SHORT, "madqrl", seed=7, iterations=2)
    b = run_link(SHORT, "madqrl", seed=7, iterations=2)
    c = run_link(SHORT, "madqrl", seed=8, iterations=2)
    for name in SLOT_ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.sinr_db, c.sinr_db)
    assert a.summary()["learner_memory_bytes"] > 0


def test_policies_share_the_channel_of_a_seed():
    """The first slot of an iteration sees the same placement and fading whatever acts."""
    learn = LinkScenario(SHORT, "qlearning", seed=3)
    rand = LinkScenario(SHORT, "qlearning", seed=3, policy="random")
    np.testing.assert_array_equal(
        learn.channel.shadowing.values_db, rand.channel.shadowing.values_db
    )
    assert learn._place()[0].tolist() == rand._place()[0].tolist()


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown learner kind"):
        run_link(SHORT, "sarsa")
    with pytest.raises(ValueError, match="unknown policy"):
        run_link(SHORT, "madqrl", policy="greedy")
    with pytest.raises(ValueError, match="iterations"):
        run_link(SHORT, "madqrl", iterations=0)


# --- learning demonstrably works --------------------------------------------------------

LEARNING = {
    # learner: (seeds, iterations of the default 200 slots, late iterations compared)
    "madqrl": ((0, 1, 2), 6, 2),
    "qlearning": ((0, 1, 2, 3, 4, 5), 10, 3),
}
"""Tabular Q-learning learns more slowly (the paper's point), and its runs are cheap, so
it gets more iterations and seeds; MADQRL's CNN updates cost about 1.5 ms a robot-slot."""

MARGINS = {"mean_utility_a": 1.0, "mean_utility_b": 1.0, "success_rate": 0.03}
"""The least improvement asserted (dB for utilities). The measured ones are several times
larger; ``pytest -s`` prints them."""


@pytest.mark.parametrize("kind", ["qlearning", "madqrl"])
def test_both_learners_beat_random_and_their_own_first_iteration(kind):
    seeds, iterations, late = LEARNING[kind]
    config = LinkConfig()
    late_rows, first_rows, random_rows = [], [], []
    for seed in seeds:
        learned = run_link(config, kind, seed, iterations)
        uniform = run_link(config, kind, seed, iterations, policy="random")
        late_rows.append(learned.window(iterations - late))
        first_rows.append(learned.iteration(0))
        random_rows.append(uniform.window(iterations - late))  # the same placements

    def mean(rows, key):
        return float(np.mean([row[key] for row in rows]))

    report = []
    for key, margin in MARGINS.items():
        learned_v, first_v, random_v = (mean(r, key) for r in (late_rows, first_rows, random_rows))
        report.append(f"{key}: random {random_v:.3f} first {first_v:.3f} learned {learned_v:.3f}")
        assert learned_v > random_v + margin, report[-1]
        assert learned_v > first_v + margin, report[-1]
    print(f"\n{kind}: " + "; ".join(report))
