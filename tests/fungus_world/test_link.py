"""The link scenario: config and presets, the slot mechanics, the arms, the metrics on
hand-built slots, the adaptive interferer, determinism."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fungus_world import ConfigError
from fungus_world.link import (
    ARMS,
    SLOT_ARRAYS,
    LinkConfig,
    LinkScenario,
    run_link,
    window_summary,
)
from fungus_world.link.config import SHARED_LINK_LEARNING
from smca.learning import MADQRLLearner, TabularQConfig, TabularQLearner
from smca.learning.uniform import UniformChoice

SHORT = LinkConfig(slots=30)


def _error(call) -> str:
    with pytest.raises(ConfigError) as info:
        call()
    message = str(info.value)
    assert "\n" not in message
    return message


# --- config and presets -----------------------------------------------------------------


def test_defaults_are_the_paper_preset():
    cfg = LinkConfig()
    assert cfg == LinkConfig.preset("paper")
    assert cfg.field_size_m == 1000 and cfg.slots == 100 and cfg.moves == 8
    assert cfg.power_levels == cfg.radio.n_power_levels == 50  # eq. 1, L = 50
    assert not cfg.silent_level and cfg.power_actions == 50
    assert [cfg.level_of(a) for a in (0, 49)] == [1, 50]  # i Q_U / L, i = 1..50
    assert cfg.radio.tx_power_mw(1) == pytest.approx(100.0 / 50)
    assert cfg.transmitter_utility == "rate" and cfg.move_cost_db == 10.0
    assert cfg.slot_s == pytest.approx(cfg.step_length_m / cfg.radio.robot_speed_mps)
    assert cfg.bits_per_slot == int(cfg.slot_s * 3e6 // 8000) * 8000


def test_paper_preset_settings_reach_the_learners():
    scenario = LinkScenario(LinkConfig(), "madqrl", seed=0)
    for learner, n_actions in ((scenario.learner_a, 50), (scenario.learner_b, 9)):
        assert isinstance(learner, MADQRLLearner) and learner.n_actions == n_actions
        c = learner.config
        assert (c.optimizer, c.loss, c.batch_size, c.learning_starts) == ("sgd", "mse", 1, 1)
        assert c.grad_clip_norm is None and c.momentum == 0 and c.weight_decay == 0
        assert c.updates_per_slot == 4 and c.target_sync_interval == 1
        assert c.compute == "numpy"  # plain SGD, the fast path
        assert c.replay_capacity is None and learner.replay.capacity is None  # E unbounded
        assert type(learner.optimizer).__name__ == "SGD"
        assert c.epsilon.decay_steps == 1000 and c.epsilon.end == 0.001
        assert c.sequence_length == 35 and c.grid_side == 6  # the paper's 6 x 6 state image
    a, b = scenario.learner_a, scenario.learner_b  # ours, per robot: discount, step, units
    assert (a.config.gamma, a.learning_rate, a.config.reward_scale) == (0.0, 0.003, 1.0)
    assert (b.config.gamma, b.learning_rate, b.config.reward_scale) == (0.9, 0.001, 20.0)


def test_role_settings_reach_only_their_robot():
    cfg = LinkConfig.preset(
        "paper", {"learning": {"madqrl": {"receiver": {"gamma": 0.8, "reward_scale": 4.0}}}}
    )
    a, b = cfg.learner_config("a", "madqrl", 0), cfg.learner_config("b", "madqrl", 0)
    assert (a.gamma, a.reward_scale) == (0.0, 1.0)  # A keeps the preset's own settings
    assert (b.gamma, b.reward_scale, b.learning_rate) == (0.8, 4.0, 0.001)
    steps = LinkConfig.preset("paper", {"learning": {"madqrl": {"receiver": {"step": 0.02}}}})
    assert steps.learner_config("b", "madqrl", 0).learning_rate == 0.02
    assert steps.learner_config("a", "madqrl", 0).learning_rate == 0.003
    shared = LinkConfig.preset("paper", {"learning": SHARED_LINK_LEARNING})  # the ablation
    for robot in ("a", "b"):
        c = shared.learner_config(robot, "madqrl", 0)
        assert (c.gamma, c.learning_rate, c.reward_scale) == (0.6, 0.001, 1.0)
        assert c.replay_capacity == 2000
    tuned = LinkConfig.preset("tuned")  # the tuned preset keeps one discount and step for both
    assert tuned.learner_config("b", "madqrl", 0).gamma == tuned.learning.madqrl.gamma == 0.3
    assert tuned.learner_config("b", "madqrl", 0).reward_scale == 1.0
    # the tables take each robot's own discount and step (alpha) the same way
    table = {"qlearning_compact": {"transmitter": {"gamma": 0.0, "step": 0.3}}}
    tables = LinkConfig.preset("paper", {"learning": table})
    ta, tb = (tables.learner_config(r, "qlearning-compact", 0) for r in ("a", "b"))
    assert (ta.gamma, ta.alpha) == (0.0, 0.3) and (tb.gamma, tb.alpha) == (0.8, 0.1)
    assert "reward_scale" in _error(
        lambda: LinkConfig(learning={"qlearning": {"receiver": {"reward_scale": 2.0}}})
    )


def test_tuned_preset_settings_reach_the_learners():
    cfg = LinkConfig.preset("tuned")
    assert cfg.power_levels == 10 and cfg.silent_level and cfg.power_actions == 11
    assert cfg.transmitter_utility == "sinr" and cfg.power_cost_db * cfg.power_levels == 5.0
    scenario = LinkScenario(cfg, "madqrl", seed=0)
    c = scenario.learner_a.config
    assert (c.optimizer, c.loss, c.batch_size, c.learning_starts) == ("adam", "huber", 32, 32)
    assert c.grad_clip_norm == 10.0 and c.gamma == 0.3 and c.compute == "matmul"
    assert c.epsilon.decay_steps == 40 * 11 and scenario.learner_b.config.epsilon.decay_steps == 360
    assert type(scenario.learner_a.optimizer).__name__ == "Adam"
    table = LinkScenario(cfg, "qlearning-compact", seed=0).learner_a.config
    assert table.alpha == 0.2 and table.window == 0


def test_a_toml_file_overrides_any_setting_over_a_preset(tmp_path):
    path = tmp_path / "link.toml"
    path.write_text(
        "slots = 50\nmove_cost_db = 3.0\n\n[radio]\nn_power_levels = 20\n\n"
        "[learning.madqrl]\nlearning_rate = 0.0005\nupdates_per_slot = 2\n\n"
        "[learning.receiver_epsilon]\ndecay_steps = 77\n\n"
        "[learner_a.qlearning_compact]\nalpha = 0.3\n"
    )
    cfg = LinkConfig.preset_file("tuned", str(path))
    assert cfg.slots == 50 and cfg.power_levels == 20 and cfg.silent_level  # tuned kept
    assert cfg.radio.slot_duration_s == 10.0  # untouched radio fields stay the preset's
    b = cfg.learner_config("b", "madqrl", 0)
    assert b.learning_rate == 0.0005 and b.updates_per_slot == 2 and b.optimizer == "adam"
    assert b.epsilon.decay_steps == 77
    assert cfg.learner_config("a", "qlearning-compact", 0).alpha == 0.3
    assert LinkConfig.from_mapping(json.loads(cfg.model_dump_json())) == cfg


def test_config_errors_are_one_line_and_name_the_field(tmp_path):
    assert _error(lambda: LinkConfig(slots=0)).startswith("slots: Input should be greater")
    assert "start_distance_m" in _error(lambda: LinkConfig(start_distance_m=(400, 300)))
    message = _error(lambda: LinkConfig(learner_b={"madqrl": {"batch": 3}}))
    assert message.startswith("learner_b.madqrl: batch: Extra inputs are not permitted")
    assert "learning.madqrl.optimizer" in _error(
        lambda: LinkConfig(learning={"madqrl": {"optimizer": "rmsprop"}})
    )
    assert "unknown preset" in _error(lambda: LinkConfig.preset("fast"))
    path = tmp_path / "bad.toml"
    path.write_text("slots = -1\n")
    assert _error(lambda: LinkConfig.preset_file("paper", str(path))).startswith(f"{path}: slots:")


# --- the slot mechanics -----------------------------------------------------------------


def test_a_run_records_every_slot_and_sums_its_summaries():
    result = run_link(SHORT, "qlearning-compact", seed=1, iterations=3)
    assert result.iterations == 3 and result.slots == 30
    for name in SLOT_ARRAYS:
        assert getattr(result, name).shape == (3, 30)
    s = result.summary()
    bits = result.delivered_bits.sum()
    tx, motion = result.transmit_energy_j.sum(), result.motion_energy_j.sum()
    assert s["radio_energy_efficiency"] == pytest.approx(bits / (tx + motion))  # sum / sum
    idle = 2 * SHORT.robot_idle_power_w * SHORT.slot_s * 90
    assert s["energy_efficiency"] == pytest.approx(bits / (tx + motion + idle))
    assert s["delivery_ratio"] == pytest.approx(result.delivered.mean())
    assert s["learner_memory_bytes_a"] == 600 * 50 * 4  # dense float32 table, 50 actions
    rows = result.iteration_summaries()
    assert [r["iteration"] for r in rows] == [1, 2, 3]
    assert sum(r["delivered_bits"] for r in rows) == pytest.approx(bits)
    assert all(isinstance(v, (int, float, str)) for v in s.values())


def test_utilities_and_energies_follow_the_slot_rules():
    cfg = LinkConfig.preset("tuned", {"slots": 40})
    result = run_link(cfg, "random", seed=2, iterations=2)
    level, move = result.power_level, result.move
    np.testing.assert_allclose(result.utility_a, result.sinr_db - cfg.power_cost_db * level)
    np.testing.assert_allclose(result.utility_b, result.sinr_db - cfg.move_cost_db * (move != 0))
    silent = level == 0
    assert silent.any() and np.all(result.sinr_db[silent] == cfg.sinr_floor_db)
    assert not result.delivered[silent].any() and np.all(result.transmit_energy_j[silent] == 0)
    moving_cost = float(np.unique(result.motion_energy_j[move != 0])[0])
    assert moving_cost == pytest.approx(7.69 * cfg.step_length_m)  # (kappa1 v + kappa2) t
    full = cfg.radio.circuit_power_w * cfg.slot_s + 0.1 * cfg.slot_s / cfg.radio.pa_efficiency
    assert result.transmit_energy_j[level == 10] == pytest.approx(full)
    assert result.memory_bytes_a.tolist() == [0, 0]


def test_the_rate_utility_counts_delivered_megabits():
    cfg = LinkConfig(slots=20, transmitter_utility="rate")
    result = run_link(cfg, "full-power", seed=4, iterations=1)
    rate = result.delivered_bits / cfg.slot_s / 1e6
    np.testing.assert_allclose(result.utility_a, rate - cfg.power_cost_mbps * 50)


def test_b_stays_inside_the_field_and_its_roam_radius():
    a, b = np.array([5.0, 5.0]), np.array([5.0, 60.0])
    for roam, most in ((None, np.hypot(1000, 1000)), (30.0, 55.0 + 30.0)):
        cfg = LinkConfig(slots=300, step_length_m=25.0, roam_radius_m=roam)
        scenario = LinkScenario(cfg, "random", seed=0)
        scenario._place = lambda: (a, b, np.zeros((2, 2)))
        scenario.run_iteration()
        result = scenario.result()
        assert result.distance_m.max() <= most + 1e-9
        assert (result.move == 0).mean() > 1 / 9  # refused moves leave B where it was
        assert np.all(result.motion_energy_j[result.move == 0] == 0)


# --- arms -------------------------------------------------------------------------------


def test_every_arm_runs_on_the_same_channel():
    results = {arm: run_link(SHORT, arm, seed=3, iterations=2) for arm in ARMS}
    kinds = {
        "madqrl": MADQRLLearner,
        "qlearning": TabularQLearner,
        "qlearning-compact": TabularQLearner,
    }
    for arm, result in results.items():
        assert result.arm == arm and result.summary()["arm"] == arm
        if arm in kinds:
            assert all(isinstance(x, kinds[arm]) for x in result.learners)
        else:
            assert result.learners == (None, None) and result.memory_bytes_a.sum() == 0
    full = results["full-power"]
    assert np.all(full.power_level == 50) and np.all(full.move == 0)
    assert full.motion_energy_j.sum() == 0
    rand = results["random"]
    assert rand.power_level.min() >= 1 and len(np.unique(rand.power_level)) > 20
    assert (rand.move != 0).mean() > 0.5
    # the probe slot of each iteration sees the same channel whatever acts
    learn = LinkScenario(SHORT, "madqrl", seed=3)
    other = LinkScenario(SHORT, "random", seed=3)
    np.testing.assert_array_equal(
        learn.channel.shadowing.values_db, other.channel.shadowing.values_db
    )
    assert learn._place()[0].tolist() == other._place()[0].tolist()


def test_the_papers_qlearning_is_a_table_over_the_state_sequence_that_grows():
    result = run_link(SHORT, "qlearning", seed=5, iterations=3)
    a, _ = result.learners
    assert isinstance(a.config, TabularQConfig)
    assert a.config.window == 11 and a.config.table == "sparse"
    assert a.config.n_states > 10**40  # mu has 35 variables: no dense table could hold it
    assert 0.5 * 90 < a.visited_states <= 90  # about one new state sequence per slot
    assert result.memory_bytes_a[0] < result.memory_bytes_a[-1]
    compact = run_link(SHORT, "qlearning-compact", seed=5, iterations=3)
    assert compact.learners[0].config.window == 0
    assert len(set(compact.memory_bytes_a.tolist())) == 1  # dense: allocated up front


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown arm"):
        run_link(SHORT, "sarsa")
    with pytest.raises(ValueError, match="unknown policy"):
        run_link(SHORT, "madqrl", policy="greedy")
    with pytest.raises(ValueError, match="iterations"):
        run_link(SHORT, "madqrl", iterations=0)


# --- metrics on hand-built slots --------------------------------------------------------


def _slots(levels, delivered, bits, tx, motion, moves) -> dict[str, np.ndarray]:
    n = len(levels)
    arrays = {name: np.zeros(n) for name in SLOT_ARRAYS}
    arrays.update(
        power_level=np.array(levels, float),
        delivered=np.array(delivered, bool),
        delivered_bits=np.array(bits, float),
        transmit_energy_j=np.array(tx, float),
        motion_energy_j=np.array(motion, float),
        move=np.array(moves, float),
    )
    return arrays


def test_metrics_on_a_hand_built_case():
    # 4 slots: sent and delivered, sent and lost, silent, sent and delivered after a move
    arrays = _slots(
        levels=[5, 5, 0, 10],
        delivered=[True, False, False, True],
        bits=[900.0, 100.0, 0.0, 1000.0],
        tx=[2.0, 2.0, 0.0, 4.0],
        motion=[0.0, 0.0, 0.0, 12.0],
        moves=[0, 0, 0, 3],
    )
    s = window_summary(arrays, idle_energy_per_slot_j=1.0)
    assert s["radio_energy_efficiency"] == pytest.approx(2000.0 / 20.0)
    assert s["energy_efficiency"] == pytest.approx(2000.0 / 24.0)
    assert s["delivery_ratio"] == pytest.approx(2 / 4)  # the silent slot counts
    assert s["success_rate"] == pytest.approx(2 / 3)  # per attempt
    assert s["attempts"] == 3 and s["moves"] == 1


def test_a_silent_robot_delivers_nothing():
    arrays = _slots([0] * 5, [False] * 5, [0.0] * 5, [0.0] * 5, [0.0] * 5, [0] * 5)
    s = window_summary(arrays, idle_energy_per_slot_j=1.0)
    assert s["delivery_ratio"] == 0.0 and s["success_rate"] == 0.0 and s["attempts"] == 0
    assert s["radio_energy_efficiency"] == 0.0 and s["energy_efficiency"] == 0.0


# --- the adaptive interferer (eq. 3) ----------------------------------------------------


@pytest.mark.parametrize("utility", ["eq3", "jammer"])
def test_the_adaptive_interferer_learns_its_power_for_its_utility(utility):
    cfg = LinkConfig(slots=30, interferer="adaptive", interferer_utility=utility)
    scenario = LinkScenario(cfg, "full-power", seed=6)
    assert len(scenario.interferer_learners) == cfg.interferers
    assert all(x.n_actions == 51 for x in scenario.interferer_learners)  # levels 0..L
    for _ in range(2):
        scenario.run_iteration()
    result = scenario.result()
    assert result.interferer_levels.shape == (2, 30, cfg.interferers)
    assert "mean_interferer_level" in result.summary()
    # its utility as the scenario computes it: eq. 3 reads RSSI, the jammer SINR
    rssi, sinr, z = -70.0, 5.0, 10
    expected = (-rssi if utility == "eq3" else -sinr) - cfg.interferer_cost_db * z
    assert scenario._interferer_utility(rssi, sinr, z) == pytest.approx(expected)
    assert all(x.steps == 60 for x in scenario.interferer_learners)


def test_random_interferers_are_unchanged_by_the_option():
    a = run_link(SHORT, "full-power", seed=7, iterations=1)
    assert a.interferer_levels is None


# --- determinism --------------------------------------------------------------------------


def test_same_seed_same_run_other_seed_other_run():
    a = run_link(SHORT, "madqrl", seed=7, iterations=2)
    b = run_link(SHORT, "madqrl", seed=7, iterations=2)
    c = run_link(SHORT, "madqrl", seed=8, iterations=2)
    for name in SLOT_ARRAYS:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.sinr_db, c.sinr_db)
    assert a.summary()["learner_memory_bytes"] > 0


def test_uniform_choice_is_a_learner_that_does_not_learn(tmp_path):
    learner = UniformChoice(5, seed=1)
    picks = [learner.act(np.zeros(2)) for _ in range(200)]
    assert set(picks) == set(range(5)) and learner.steps == 200
    assert learner.memory_bytes() == 0 and learner.observe(None, 0, 1.0, None) is None
    learner.save(tmp_path / "u.npz")
    again = UniformChoice.load(tmp_path / "u.npz")
    assert [again.act(np.zeros(2)) for _ in range(5)] == [
        learner.act(np.zeros(2)) for _ in range(5)
    ]
