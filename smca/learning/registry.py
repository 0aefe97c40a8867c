"""Learner kinds by name: what the ``kind`` of a learner config, and the learner class a
checkpoint names, resolve to.

The built-in kinds are known by the module that defines them and imported on first use,
so a mind whose learner is tabular never imports torch. A researcher's own learner class
joins them with :func:`register_learner`, and is then built from learner configs and
mind configs and reloaded from checkpoints like the built-in ones.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from smca.learning.protocol import Learner

T = TypeVar("T", bound=type)

LEARNER_METHODS: tuple[str, ...] = tuple(
    name
    for name, value in vars(Learner).items()
    if not name.startswith("_") and (callable(value) or isinstance(value, classmethod))
)
"""The methods of the :class:`~smca.learning.protocol.Learner` protocol, read from it."""

LEARNER_ATTRIBUTES: tuple[str, ...] = tuple(Learner.__annotations__)
"""The attributes every learner instance carries, read from the protocol."""

_BUILT_IN: dict[str, tuple[str, str, str]] = {
    "qlearning": ("smca.learning.tabular", "TabularQLearner", "TabularQConfig"),
    "madqrl": ("smca.learning.madqrl", "MADQRLLearner", "MADQRLConfig"),
}
"""kind -> (module, learner class, config class), imported when the kind is first used."""

_REGISTERED: dict[str, tuple[type, type[BaseModel] | None]] = {}


def missing_learner_methods(cls: type) -> list[str]:
    """The protocol methods ``cls`` lacks (not defined, or not callable)."""
    return [name for name in LEARNER_METHODS if not callable(getattr(cls, name, None))]


def missing_learner_parts(learner: object) -> list[str]:
    """The protocol methods and attributes the instance ``learner`` lacks."""
    missing = missing_learner_methods(type(learner))
    return missing + [name for name in LEARNER_ATTRIBUTES if not hasattr(learner, name)]


def register_learner(kind: str, *, config: type[BaseModel] | None = None) -> Callable[[T], T]:
    """Class decorator: make a learner class the learner of ``kind``.

    Learner configs (``{"kind": kind, ...}``), mind configs and checkpoints then find it.
    Built from a config, the learner gets ``cls(config_model)`` when it has a pydantic
    config class (``config=`` here, or a ``config_class`` attribute on the class), and
    ``cls(**fields)`` otherwise. The class must have every method of the
    :class:`~smca.learning.protocol.Learner` protocol (see
    :func:`smca.testing.check_learner`).
    """
    if not isinstance(kind, str) or not kind.strip() or ":" in kind:
        raise ValueError(f"a learner kind is a plain name such as 'bandit', not {kind!r}")

    def decorate(cls: T) -> T:
        if not inspect.isclass(cls):
            raise TypeError(f"register_learner({kind!r}) decorates a class, not {cls!r}")
        missing = missing_learner_methods(cls)
        if missing:
            raise TypeError(
                f"{cls.__name__} cannot be learner kind {kind!r}: it lacks the Learner "
                f"method{'s' if len(missing) > 1 else ''} {', '.join(missing)}"
            )
        config_class = config if config is not None else getattr(cls, "config_class", None)
        if config_class is not None and not (
            inspect.isclass(config_class) and issubclass(config_class, BaseModel)
        ):
            raise TypeError(f"learner kind {kind!r}: config must be a pydantic model class")
        if kind in _BUILT_IN:
            raise ValueError(f"learner kind {kind!r} is built in; choose another name")
        taken = _REGISTERED.get(kind)
        if taken is not None and _qualified(taken[0]) != _qualified(cls):
            raise ValueError(f"learner kind {kind!r} is already {_qualified(taken[0])}")
        _REGISTERED[kind] = (cls, config_class)
        return cls

    return decorate


def _qualified(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def learner_kinds() -> tuple[str, ...]:
    """Every kind a learner config may name, built-in first."""
    return (*_BUILT_IN, *_REGISTERED)


def named_kind(kind: object) -> object:
    """The registered kind a config's ``kind`` names: a plain name as it is, and
    ``"module:name"`` the kind ``name`` once ``module`` is imported, by the rule of
    ``"module:Class"`` agent types (the working directory or an installed package only,
    :mod:`smca.agent_modules`); the module must register ``name`` itself."""
    if not isinstance(kind, str) or ":" not in kind:
        return kind
    from smca.agent_modules import import_agent_module
    from smca.core import MindError

    module_name, _, name = kind.partition(":")
    module = import_agent_module(module_name, kind, what="learner kind")
    registered = _REGISTERED.get(name)
    if registered is None or registered[0].__module__ != module.__name__:
        own = [k for k, (cls, _) in _REGISTERED.items() if cls.__module__ == module.__name__]
        raise MindError(
            f"learner kind {kind!r}: module {module_name!r} registers no learner kind "
            f"{name!r} (it registers {', '.join(map(repr, own)) or 'none'}; decorate the "
            f"class with @smca.learning.register_learner({name!r}))"
        )
    return name


def _resolve(kind: str) -> tuple[type, type[BaseModel] | None]:
    if kind in _REGISTERED:
        return _REGISTERED[kind]
    module_name, class_name, config_name = _BUILT_IN[kind]
    module = importlib.import_module(module_name)
    return getattr(module, class_name), getattr(module, config_name)


def learner_class(kind: str) -> type:
    """The learner class of ``kind``; ``KeyError`` naming the known kinds otherwise."""
    if kind not in _BUILT_IN and kind not in _REGISTERED:
        raise KeyError(f"unknown learner kind {kind!r}; known: {', '.join(learner_kinds())}")
    return _resolve(kind)[0]


def learner_class_named(class_name: object) -> type | None:
    """The registered (or built-in) learner class called ``class_name``, as a checkpoint
    names it, or ``None``. Only registered classes are ever returned: a file cannot make
    smca import anything."""
    for cls, _ in _REGISTERED.values():
        if cls.__name__ == class_name:
            return cls
    for kind, (_, name, _) in _BUILT_IN.items():
        if name == class_name:
            return _resolve(kind)[0]
    return None


def kind_of(learner: object) -> str | None:
    """The kind ``learner``'s class is registered as, if any."""
    cls = type(learner)
    for kind, (registered, _) in _REGISTERED.items():
        if registered is cls:
            return kind
    for kind, (_, name, _) in _BUILT_IN.items():
        if name == cls.__name__ and cls.__module__ == _BUILT_IN[kind][0]:
            return kind
    return None


def _kind_error(kind: object) -> ValidationError:
    """The error pydantic gives for a discriminated union, so loaders that report
    pydantic errors by field report this one the same way."""
    if kind is None:
        detail: dict[str, Any] = {
            "type": "union_tag_not_found",
            "loc": ("kind",),
            "input": kind,
            "ctx": {"discriminator": "'kind'"},
        }
    else:
        detail = {
            "type": "union_tag_invalid",
            "loc": ("kind",),
            "input": kind,
            "ctx": {
                "discriminator": "'kind'",
                "tag": str(kind),
                "expected_tags": ", ".join(repr(k) for k in learner_kinds()),
            },
        }
    return ValidationError.from_exception_data("LearnerConfig", [detail])


def parse_learner_config(data: Mapping[str, Any] | BaseModel) -> BaseModel | dict[str, Any]:
    """Validate a learner config: a mapping with a ``kind`` (e.g. a TOML table), or a
    config model already built. Raises pydantic's ``ValidationError`` naming the bad field
    or the unknown ``kind`` (with the known ones)."""
    if isinstance(data, BaseModel):
        kind = getattr(data, "kind", None)
        if isinstance(kind, str) and kind in learner_kinds():
            config_class = _resolve(kind)[1]
            if config_class is not None and isinstance(data, config_class):
                return data
        for _, config_class in _REGISTERED.values():
            if config_class is not None and isinstance(data, config_class):
                return data
        raise TypeError(f"{type(data).__name__} is not the config of a registered learner kind")
    if not isinstance(data, Mapping):
        raise TypeError(
            f"a learner config is a table with a 'kind' ({', '.join(learner_kinds())}), "
            f"not {type(data).__name__}"
        )
    kind = named_kind(data.get("kind"))
    if not isinstance(kind, str) or kind not in learner_kinds():
        raise _kind_error(kind)
    config_class = _resolve(kind)[1]
    fields = {**data, "kind": kind}
    if config_class is None:
        return fields
    if "kind" not in config_class.model_fields:
        fields.pop("kind")
    return config_class.model_validate(fields)


def make_learner(config: Mapping[str, Any] | BaseModel) -> Learner:
    """Build the learner a config names by its ``kind``."""
    if not isinstance(config, Mapping | BaseModel):
        missing = missing_learner_parts(config)
        if missing:
            raise TypeError(
                f"{type(config).__name__} is not a Learner: it lacks {', '.join(missing)} "
                f"(smca.testing.check_learner checks a learner class)"
            )
        raise TypeError(f"{type(config).__name__} is a learner, not a learner config")
    parsed = parse_learner_config(config)
    if isinstance(parsed, BaseModel):
        kind = getattr(parsed, "kind", None)
        if not (isinstance(kind, str) and kind in learner_kinds()):
            kind = next(k for k, (_, c) in _REGISTERED.items() if c and isinstance(parsed, c))
        return _resolve(kind)[0](parsed)
    kind = parsed.pop("kind")
    cls = _resolve(kind)[0]
    try:
        return cls(**parsed)
    except TypeError as error:
        raise ValueError(f"learner kind {kind!r} ({cls.__name__}): {error}") from None
