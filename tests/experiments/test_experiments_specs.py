"""Run specs and seeds: stable keys and reproducible seed lists are what resuming relies on."""

import subprocess
import sys

import pytest
from smca_experiments.specs import RunSpec, make_specs, spawn_seeds


def test_spawn_seeds_is_the_same_list_for_the_same_root() -> None:
    assert spawn_seeds(2024, 20) == spawn_seeds(2024, 20)
    assert spawn_seeds(2024, 20) != spawn_seeds(2025, 20)


def test_spawn_seeds_keeps_its_prefix_and_gives_distinct_32_bit_ints() -> None:
    seeds = spawn_seeds(7, 200)
    assert spawn_seeds(7, 50) == seeds[:50]
    assert len(set(seeds)) == 200
    assert all(isinstance(seed, int) and 0 <= seed < 2**32 for seed in seeds)
    assert spawn_seeds(7, 0) == []


def test_key_ignores_config_key_order_and_tuple_versus_list() -> None:
    a = RunSpec("ladder", {"mind": "reactive", "steps": (1, 2)}, 3)
    b = RunSpec("ladder", {"steps": [1, 2], "mind": "reactive"}, 3)
    assert a.key == b.key and a == b and hash(a) == hash(b)
    assert a.config == {"mind": "reactive", "steps": [1, 2]}


def test_key_changes_with_experiment_config_and_seed() -> None:
    base = RunSpec("ladder", {"x": 1}, 3).key
    assert RunSpec("paper", {"x": 1}, 3).key != base
    assert RunSpec("ladder", {"x": 2}, 3).key != base
    assert RunSpec("ladder", {"x": 1.0}, 3).key != base
    assert RunSpec("ladder", {"x": 1}, 4).key != base


def test_key_is_the_same_in_another_interpreter() -> None:
    code = (
        "from smca_experiments.specs import RunSpec\n"
        "print(RunSpec('e', {'b': [1, 'z'], 'a': 0.5}, 9).key)"
    )
    other = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert other == RunSpec("e", {"a": 0.5, "b": [1, "z"]}, 9).key


def test_spec_copies_the_callers_config() -> None:
    config = {"layers": [1, 2]}
    spec = RunSpec("e", config, 0)
    config["layers"].append(3)
    assert spec.config == {"layers": [1, 2]}


@pytest.mark.parametrize(
    ("config", "seed", "error"),
    [
        ({"f": object()}, 0, TypeError),
        ({"f": float("nan")}, 0, TypeError),
        ({}, True, TypeError),
        ({}, -1, ValueError),
        ([1, 2], 0, TypeError),
    ],
)
def test_spec_rejects_what_cannot_be_a_run(config: object, seed: object, error: type) -> None:
    with pytest.raises(error):
        RunSpec("e", config, seed)  # type: ignore[arg-type]


def test_make_specs_is_config_major_and_rejects_repeats() -> None:
    specs = make_specs("e", [{"a": 1}, {"a": 2}], [10, 20])
    assert [(s.config["a"], s.seed) for s in specs] == [(1, 10), (1, 20), (2, 10), (2, 20)]
    with pytest.raises(ValueError, match="listed twice"):
        make_specs("e", [{"a": 1}, {"a": 1}], [10])
