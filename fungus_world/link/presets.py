"""The two presets of the experiment, as tables of config values.

``paper`` follows the paper where it speaks (Algorithm 1 and eq. 9): plain stochastic
gradient descent on the squared TD error, C single-experience steps per slot from the
first slot, the target from the previous slot's parameters, an unbounded experience
memory, no minibatch, clipping, Huber loss or warm-up. Where the paper is silent the
value names its source (the anti-jamming code of the same group,
``reference/radio_dqn_notes.md``) or says "ours".

``tuned`` is the engineering the experiment used before it followed the paper (Adam,
Huber loss, gradient clipping, minibatches of 32 after a warm-up of 32 slots, a short
discount, a bounded ring memory), kept as an ablation.

A preset is a table of config values: :data:`LINK_PRESETS` for
:class:`~fungus_world.link.LinkConfig` (whose defaults are the paper preset) and
:data:`FIELD_PRESETS` for the field. :func:`deep_merge` lays a user's TOML over one. How
the learners learn is one configuration both scenarios read:
:mod:`fungus_world.radio_learning`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from fungus_world.errors import ConfigError
from fungus_world.loading import LoadableConfig, read_table
from fungus_world.radio_learning import (
    LEARNER_KINDS,
    TUNED_LEARNING,
    MADQRLLearning,
    RadioLearning,
    TableLearning,
    TableSettings,
    tuned_epsilon,
)

PRESETS: tuple[str, ...] = ("paper", "tuned")


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``over`` laid on it; tables merge key by key, other values replace."""
    out = dict(base)
    for key, value in over.items():
        old = out.get(key)
        if isinstance(value, Mapping) and isinstance(old, Mapping):
            out[key] = deep_merge(old, value)
        else:
            out[key] = value
    return out


class PresetConfig(LoadableConfig):
    """Mixin of the configs built from a preset (put it before ``BaseModel``):
    ``preset(name, overrides)`` and ``preset_file(name, path)``."""

    presets: ClassVar[Mapping[str, Mapping[str, Any]]] = {}
    """The table of config values of each preset name."""

    @classmethod
    def preset(
        cls,
        name: str = "paper",
        overrides: Mapping[str, Any] | None = None,
        source: str | None = None,
    ):
        """The config of preset ``name`` ("paper" or "tuned") with ``overrides`` (a table
        of fields, e.g. parsed TOML) laid over it."""
        if name not in PRESETS:
            raise ConfigError(f"unknown preset {name!r}; use one of {', '.join(PRESETS)}")
        if overrides is not None and not isinstance(overrides, Mapping):
            what = cls.config_name
            raise ConfigError(f"{source or what}: a {what} config must be a table of fields")
        return cls.from_mapping(deep_merge(cls.presets[name], overrides or {}), source=source)

    @classmethod
    def preset_file(cls, name: str, path: str | None):
        """Preset ``name`` with the fields of a TOML/JSON file (if any) laid over it."""
        if path is None:
            return cls.preset(name)
        return cls.preset(name, read_table(path), source=str(path))


__all__ = [
    "LEARNER_KINDS",
    "PRESETS",
    "TUNED_LEARNING",
    "MADQRLLearning",
    "PresetConfig",
    "RadioLearning",
    "TableLearning",
    "TableSettings",
    "deep_merge",
    "tuned_epsilon",
]
