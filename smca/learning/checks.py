"""A check a researcher runs on a learner of their own before plugging it in (re-exported
as :func:`smca.testing.check_learner`)."""

from __future__ import annotations

import inspect
import tempfile
from pathlib import Path

import numpy as np

from smca.learning.registry import LEARNER_ATTRIBUTES, missing_learner_methods


def check_learner(learner: object, observation: np.ndarray | None = None) -> None:
    """Raise ``AssertionError`` unless ``learner`` keeps the :class:`Learner` protocol,
    naming every method (and, for an instance, attribute) it lacks.

    Given an instance and an ``observation`` it also runs it: ``act`` and ``greedy``
    return an action in ``0..n_actions-1``, ``q_values`` one value per action,
    ``observe`` takes a transition, ``memory_bytes`` is the sum of
    ``memory_breakdown``, and ``save`` then ``load`` gives back the same Q-values.
    """
    cls = learner if inspect.isclass(learner) else type(learner)
    missing = missing_learner_methods(cls)
    if not inspect.isclass(learner):
        missing += [name for name in LEARNER_ATTRIBUTES if not hasattr(learner, name)]
    assert not missing, (
        f"{cls.__name__} is not a Learner: it lacks {', '.join(missing)} "
        f"(see smca.learning.Learner for what each does)"
    )
    if inspect.isclass(learner) or observation is None:
        return
    name = cls.__name__
    n = learner.n_actions
    assert isinstance(n, int | np.integer) and n >= 1, f"{name}.n_actions must be an int >= 1"
    observation = np.asarray(observation, dtype=np.float64)
    learner.begin_episode()
    for method in ("act", "greedy"):
        action = getattr(learner, method)(observation)
        assert isinstance(action, int | np.integer) and not isinstance(action, bool), (
            f"{name}.{method} returned {action!r}, not an int action"
        )
        assert 0 <= action < n, f"{name}.{method} returned {action}, not in 0..{n - 1}"
    q = np.asarray(learner.q_values(observation))
    assert q.shape == (n,), f"{name}.q_values has shape {q.shape}, expected ({n},)"
    learner.observe(observation, int(action), 1.0, observation, done=False)
    breakdown = learner.memory_breakdown()
    assert isinstance(breakdown, dict), f"{name}.memory_breakdown must return a dict"
    assert learner.memory_bytes() == sum(breakdown.values()), (
        f"{name}.memory_bytes is not the sum of memory_breakdown"
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "learner"
        learner.save(path)
        loaded = cls.load(path)
    assert type(loaded) is cls, f"{name}.load returned a {type(loaded).__name__}"
    assert np.allclose(np.asarray(loaded.q_values(observation)), learner.q_values(observation)), (
        f"{name}: the Q-values after save and load differ"
    )
