"""Short field runs of every arm pinned to the bits they gave before the field's loop was
made cheaper: a change that moves any float of a run (a sum reordered, a cast, a draw
taken in another order) fails here, so the committed records stay reproducible."""

import hashlib
import json
import math

import pytest
import torch

from fungus_world.field import FieldConfig, run_field

PAPER_FIELD = {  # smca_experiments.paper_config.PAPER_FIELD, written out: the pins hold it
    "rows": 10,
    "cols": 10,
    "chargers": 2,
    "slots": 30,
    "tasks": [
        {"name": "ploughing", "robots": 2, "base_slots": 6, "moisture_factor": -1.0},
        {"name": "levelling", "robots": 2, "base_slots": 4, "slope_factor": 5.0},
        {"name": "manuring", "robots": 2, "base_slots": 2},
        {"name": "sowing", "robots": 2, "base_slots": 3},
    ],
}

# (arm, seed): (fingerprint, delivered bits, transmit energy J) of 3 iterations
PINS = {
    ("madqrl", 3): ("1002ceb7e9c4d780", 69814400605.66682, 35843.33333333333),
    ("madqrl", 11): ("483d5e8e0ab5d9bb", 73405480317.35878, 36406.0),
    ("qlearning", 3): ("843536f0fc23a6b3", 72438595299.8551, 36041.33333333333),
    ("qlearning", 11): ("042785961780e56a", 76451171273.97736, 36474.0),
    ("qlearning-compact", 3): ("4818ffa8b6e92e5c", 70856712154.26945, 35982.0),
    ("qlearning-compact", 11): ("733a532d92be4dd1", 76132781332.0756, 36210.00000000001),
    ("full-power", 3): ("30c12c26d25984c5", 75051795844.84474, 45000.00000000001),
    ("full-power", 11): ("17577de320a6a76d", 65039272050.400894, 45000.00000000001),
    ("random", 3): ("acb958ecbf8b02d6", 65644172137.4032, 35934.66666666667),
    ("random", 11): ("dba277b1c6e6ab2e", 76092563030.82417, 36062.66666666667),
    ("oracle", 3): ("07a0996f05b01747", 96678433621.68942, 30842.66666666667),
    ("oracle", 11): ("6f527a95fd3ff7a9", 80765023303.96649, 29455.999999999996),
}


def field_fingerprint(result) -> str:
    """sha256 (16 hex digits) of every per-iteration number, learner record, decision
    count and extra of a run, floats at full precision (their repr)."""
    data = {
        "iterations": result.iteration_summaries(),
        "learners": result.learners,
        "decisions": result.decisions.tolist(),
        "memory": result.memory_bytes.tolist(),
        "extra": result.extra,
    }
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]


@pytest.mark.parametrize(("arm", "seed"), sorted(PINS))
def test_short_runs_keep_their_bits(arm, seed):
    torch.set_num_threads(1)
    result = run_field(FieldConfig.preset("paper", PAPER_FIELD), arm, seed=seed, iterations=3)
    summary = result.summary()
    fingerprint, bits, energy = PINS[arm, seed]
    assert (summary["delivered_bits"], summary["transmit_energy_j"]) == (bits, energy)
    assert summary["iterations"] == 3 and summary["slots_per_iteration"] == 30
    assert field_fingerprint(result) == fingerprint


def test_the_fingerprint_sees_one_float_bit():
    result = run_field(FieldConfig.preset("paper", PAPER_FIELD), "full-power", seed=3)
    before = field_fingerprint(result)
    metrics = result.iterations[0]
    metrics.transmit_energy_j = math.nextafter(metrics.transmit_energy_j, math.inf)
    assert field_fingerprint(result) != before
