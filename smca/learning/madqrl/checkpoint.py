"""MADQRL checkpoints: a dict of tensors and JSON texts, written with ``torch.save`` and
read back with ``weights_only=True`` from a file whose members are all stored (so loading
costs no more than its size), every tensor checked against the shape its config gives it.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from typing import TypeVar

import torch

from smca.core.tunable import PositiveFloat, check_value
from smca.files import InputFileError
from smca.learning.checkpoint import (
    FORMAT_VERSION,
    CheckpointError,
    atomic_write,
    check_finite,
    check_header,
    check_rows,
    check_runtime,
    check_tensor_storage,
    check_torch_file,
    check_torch_storages,
    read_json_text,
    saved_count,
    torch_member_names,
    unreadable,
)
from smca.learning.madqrl.config import MADQRLConfig
from smca.learning.madqrl.state import LearnerState
from smca.learning.replay import ReplayMemory
from smca.limits import current_limits

L = TypeVar("L", bound=LearnerState)

CHECKPOINT_FORMAT = "smca.learning.madqrl"
MEMBER_NAMES = torch_member_names
"""Which members a checkpoint may hold: what ``torch.save`` writes."""
_RUNTIME = ("steps", "learn_slots", "epsilon", "rng")
_CHECKPOINT_KEYS = (
    "format",
    "format_version",
    "config",
    "runtime",
    "online",
    "target",
    "optimizer",
    "replay",
    "history",
)


def save(learner: LearnerState, path: str | os.PathLike[str]) -> None:
    """Write weights, optimiser state, replay, window and run-time state, atomically."""
    runtime = {
        "steps": saved_count(learner.steps),
        "learn_slots": saved_count(learner.learn_slots),
        "epsilon": learner.epsilon,
        "rng": learner.rng.bit_generator.state,
    }
    data = {
        "format": CHECKPOINT_FORMAT,
        "format_version": FORMAT_VERSION,
        "config": learner.config.model_dump_json(),
        "runtime": json.dumps(runtime),
        "online": learner.online.state_dict(),
        "target": {} if learner.target is None else learner.target.state_dict(),
        "optimizer": learner.optimizer.state_dict(),
        "replay": learner.replay.state_dict(),
        "history": torch.from_numpy(learner.history.copy()),
    }
    atomic_write(path, lambda handle: torch.save(data, handle))


def load(cls: Callable[[MADQRLConfig], L], path: str | os.PathLike[str]) -> L:
    """Read a checkpoint written by :func:`save`; raise :class:`CheckpointError` for any
    file that is not one. Only tensors and plain containers are unpickled
    (``weights_only=True``), from a file whose members are all stored; every tensor must
    have the shape the config gives it and finite values, and the optimiser settings must
    be the config's."""
    try:
        check_torch_file(path)
        data = torch.load(path, map_location="cpu", weights_only=True)
        check_tensor_storage(data)
        check_torch_storages(path, data)
        if not isinstance(data, dict):
            raise CheckpointError(f"{path} holds a {type(data).__name__}, not a checkpoint")
        check_header(data.get("format"), data.get("format_version"), CHECKPOINT_FORMAT)
        if sorted(data) != sorted(_CHECKPOINT_KEYS):
            raise CheckpointError(f"holds {sorted(data)}, expected {sorted(_CHECKPOINT_KEYS)}")
        if not isinstance(data["config"], str) or not isinstance(data["runtime"], str):
            raise CheckpointError("config and run-time state must be JSON texts")
        read_json_text(data["config"], "its config")
        learner = cls(MADQRLConfig.model_validate_json(data["config"]))
        runtime = check_runtime(read_json_text(data["runtime"], "runtime"), _RUNTIME)
        _restore(learner, data, runtime)
    except (CheckpointError, InputFileError) as exc:
        raise unreadable("MADQRL", path, exc) from None
    except Exception as exc:
        raise unreadable("MADQRL", path, exc) from exc
    return learner


def _restore(learner: LearnerState, data: dict, runtime: dict) -> None:
    check_tensors("online weights", data["online"], learner.online.state_dict())
    learner.online.load_state_dict(data["online"])
    if learner.target is not None:
        check_tensors("target weights", data["target"], learner.target.state_dict())
        learner.target.load_state_dict(data["target"])
    elif data["target"] != {}:
        raise CheckpointError("target weights, but the config has no target network")
    check_optimizer(learner, data["optimizer"])
    learner.optimizer.load_state_dict(data["optimizer"])
    check_replay(learner, data["replay"])
    learner.replay.load_state_dict(data["replay"])
    history = data["history"]
    if not torch.is_tensor(history) or history.dtype != torch.float32:
        raise CheckpointError("the (t, y) window is not a float32 tensor")
    if history.shape != learner.history.shape:
        raise CheckpointError("the (t, y) window does not match the config")
    check_finite("the (t, y) window", history.numpy())
    learner.history[:] = history.numpy()
    learner.steps = runtime["steps"]
    learner.learn_slots = runtime["learn_slots"]
    learner.epsilon = runtime["epsilon"]
    learner.rng.bit_generator.state = runtime["rng"]


def check_optimizer(learner: LearnerState, state: object) -> None:
    """The optimiser state a run of this config writes: its settings (all but the step
    size, which a higher layer may tune) and one finite buffer of each parameter's shape
    per kind of state."""
    fresh = learner.optimizer.state_dict()
    if not isinstance(state, dict) or sorted(state) != ["param_groups", "state"]:
        raise CheckpointError("the optimiser state is not an optimiser's")
    groups = state["param_groups"]
    if not isinstance(groups, list) or len(groups) != len(fresh["param_groups"]):
        raise CheckpointError("the optimiser's parameter groups do not match the config")
    for group, expected in zip(groups, fresh["param_groups"], strict=True):
        if not isinstance(group, dict) or sorted(group) != sorted(expected):
            raise CheckpointError("the optimiser's settings do not match the config")
        check_value(PositiveFloat, group["lr"], "optimiser learning rate")
        differ = [k for k in expected if k != "lr" and group[k] != expected[k]]
        if differ:
            raise CheckpointError(f"the optimiser's {', '.join(differ)} differ from the config's")
    buffers = state["state"]
    if not isinstance(buffers, dict):
        raise CheckpointError("the optimiser state is not an optimiser's")
    shapes = [tuple(p.shape) for p in learner.online_params]
    for index, entry in buffers.items():
        if not isinstance(index, int) or not 0 <= index < len(shapes):
            raise CheckpointError(f"optimiser state for parameter {index!r}, which is none")
        if not isinstance(entry, dict) or not entry:
            raise CheckpointError("the optimiser state is not an optimiser's")
        for key, value in entry.items():
            if not torch.is_tensor(value):
                raise CheckpointError(f"optimiser {key} is not a tensor")
            expected_shape = () if key == "step" else shapes[index]
            if tuple(value.shape) != expected_shape:
                raise CheckpointError(
                    f"optimiser {key} of parameter {index} has shape {tuple(value.shape)}, "
                    f"expected {expected_shape}"
                )
            check_finite(f"optimiser {key}", value.detach().numpy())


def check_replay(learner: LearnerState, state: object) -> None:
    """A replay memory's state of this config's columns, dtypes and shapes, with finite
    values, actions in range and no more transitions than were ever added."""
    columns = ReplayMemory.COLUMNS
    if not isinstance(state, dict) or sorted(state) != sorted([*columns, "next", "added"]):
        raise CheckpointError("the replay memory is not a replay memory's")
    for key in ("next", "added"):
        if isinstance(state[key], bool) or not isinstance(state[key], int):
            raise CheckpointError(f"replay {key} is not a whole number")
    expected = learner.replay.tensors
    check_rows("replay", {name: state[name] for name in columns}, replay_rows(learner))
    for name in columns:
        column = state[name]
        if not torch.is_tensor(column) or column.dtype != expected[name].dtype:
            raise CheckpointError(f"replay column {name!r} has the wrong dtype")
        if tuple(column.shape[1:]) != tuple(expected[name].shape[1:]) or column.ndim < 1:
            raise CheckpointError(f"replay column {name!r} has the wrong shape")
        check_finite(f"replay {name}", column.numpy())
    actions = state["actions"]
    if len(actions) and (int(actions.min()) < 0 or int(actions.max()) >= learner.n_actions):
        raise CheckpointError(f"replay actions outside 0..{learner.n_actions - 1}")
    if state["added"] < len(actions):
        raise CheckpointError("replay holds more transitions than were ever added")


def replay_rows(learner: LearnerState) -> int:
    """The most transitions a checkpoint's replay may hold: a ring's capacity, or as many
    as ``max_learner_bytes`` allows an unbounded memory (what it may grow to in a run)."""
    replay = learner.replay
    if replay.capacity is not None:
        return replay.capacity
    return current_limits().max_learner_bytes // replay.transition_bytes


def check_tensors(what: str, found: object, expected: dict[str, torch.Tensor]) -> None:
    """``found`` is a state dict with ``expected``'s names, dtypes and shapes, all finite."""
    if not isinstance(found, dict) or sorted(found) != sorted(expected):
        raise CheckpointError(f"the {what} do not match the network the config describes")
    for name, tensor in expected.items():
        value = found[name]
        if not torch.is_tensor(value) or value.dtype != tensor.dtype:
            raise CheckpointError(f"{what}: {name} is not a {tensor.dtype} tensor")
        if value.shape != tensor.shape:
            raise CheckpointError(
                f"{what}: {name} has shape {tuple(value.shape)}, the config gives "
                f"{tuple(tensor.shape)}"
            )
        check_finite(f"{what}: {name}", value.detach().numpy())
