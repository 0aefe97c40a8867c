"""Agent classes by name, so a mind can be written down in a config file.

Every concrete agent class of the standard layers is registered under its class name
(``SeekOre``) and its default agent name (``seek_ore``). A researcher's own class is
found by ``register_agent`` or, in a config, by a ``"package.module:ClassName"`` path,
imported only from the working directory or an installed package
(:mod:`smca.agent_modules`).
"""

from __future__ import annotations

import collections.abc
import importlib
import inspect
import json
import re
import types
import typing
from collections.abc import Iterable
from types import ModuleType

from smca.agent_modules import import_agent_module
from smca.core import Agent, MindError
from smca.core.agent import _snake
from smca.core.errors import AGENT_FAILURES

_REGISTRY: dict[str, type[Agent]] = {}
_LAYER_PACKAGES = (
    "smca.reflexive",
    "smca.reactive",
    "smca.deliberative",
    "smca.learning",
    "smca.metacontrol",
    "smca.metacognition",
)


def register_agent(cls: type[Agent], *names: str) -> type[Agent]:
    """Make ``cls`` nameable in configs by its class name, snake name and ``names``."""
    if not (inspect.isclass(cls) and issubclass(cls, Agent)):
        raise MindError(f"{cls!r} is not an smca Agent class")
    for name in (cls.__name__, _snake(cls.__name__), *names):
        _REGISTRY[name] = cls
    return cls


def _register_module(module: ModuleType) -> None:
    for value in vars(module).values():
        if (
            inspect.isclass(value)
            and issubclass(value, Agent)
            and value.level
            and not inspect.isabstract(value)
            and value.__module__.startswith("smca.")
        ):
            _REGISTRY.setdefault(value.__name__, value)
            _REGISTRY.setdefault(_snake(value.__name__), value)


def _load_standard() -> None:
    if _REGISTRY.get("__loaded__") is not None:
        return
    for package in _LAYER_PACKAGES:
        try:
            _register_module(importlib.import_module(package))
        except ModuleNotFoundError as error:
            if error.name != package:
                raise
    _REGISTRY["__loaded__"] = Agent


def agent_class(name: str) -> type[Agent]:
    """The agent class a config calls ``name`` (a registered name or ``module:Class``)."""
    _load_standard()
    if ":" in name:
        module_name, _, attribute = name.partition(":")
        module = import_agent_module(module_name, name)
        cls = getattr(module, attribute, None)
        if cls is None:
            raise MindError(f"agent type {name!r}: module {module_name!r} has no {attribute!r}")
        if not (inspect.isclass(cls) and issubclass(cls, Agent)):
            raise MindError(f"agent type {name!r} is not an smca Agent class")
        return cls
    if name not in _REGISTRY or name == "__loaded__":
        raise MindError(f"unknown agent type {name!r}; see `smca list` for the agent types")
    return _REGISTRY[name]


def agent_types() -> dict[str, type[Agent]]:
    """Every registered class under its class name."""
    _load_standard()
    return {cls.__name__: cls for key, cls in _REGISTRY.items() if key == cls.__name__}


def accepted_parameters(cls: type[Agent]) -> list[str]:
    """Keyword arguments ``cls`` accepts, collected along its constructors."""
    names: list[str] = []
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        for parameter in inspect.signature(init).parameters.values():
            if parameter.name == "self" or parameter.kind in (
                parameter.VAR_KEYWORD,
                parameter.VAR_POSITIONAL,
            ):
                continue
            if parameter.name not in names:
                names.append(parameter.name)
        if not any(p.kind is p.VAR_KEYWORD for p in inspect.signature(init).parameters.values()):
            break
    return names


def build_agent(type_name: str, params: dict[str, object], where: str) -> Agent:
    """An agent of ``type_name`` built from config ``params``; errors name ``where``."""
    cls = agent_class(type_name)
    accepted = accepted_parameters(cls)
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise MindError(
            f"{where} ({cls.__name__}): unknown parameter {', '.join(map(repr, unknown))}; "
            f"accepted: {', '.join(accepted) or 'none'}"
        )
    for key, value in params.items():
        if isinstance(value, str) and takes_names(cls, key):
            raise MindError(
                f"{where} ({cls.__name__}): {key} takes a list, as in "
                f"{key} = [{json.dumps(value)}], not the string {json.dumps(value)}"
            )
    try:
        return cls(**params)
    except MindError:
        raise
    except (TypeError, ValueError) as error:
        raise MindError(f"{where} ({cls.__name__}): bad parameter: {_reason(error)}") from None
    except AGENT_FAILURES as error:  # the class's own __init__ failed
        text = " ".join(str(error).split()) or "no message"
        raise MindError(
            f"{where} ({cls.__name__}): building it raised {type(error).__name__}: {text}"
        ) from error


LEARNER_KIND_HINT = (
    '; a learner of your own is named kind = "module:name", the module registering it '
    'with @smca.learning.register_learner("name")'
)


def _reason(error: Exception) -> str:
    """One line for a constructor's error: a pydantic error as ``field: message`` per
    problem (without its type codes and web links), anything else as it reads."""
    from pydantic import ValidationError

    if not isinstance(error, ValidationError):
        return " ".join(str(error).split())
    problems = []
    for detail in error.errors(include_url=False):
        where = ".".join(str(part) for part in detail["loc"])
        problems.append(f"{where}: {detail['msg']}" if where else detail["msg"])
        if detail["type"] in ("union_tag_invalid", "union_tag_not_found"):
            problems[-1] += LEARNER_KIND_HINT
    return " ".join("; ".join(problems).split())


_SEQUENCE_ORIGINS = (
    list,
    tuple,
    set,
    frozenset,
    collections.abc.Sequence,
    collections.abc.Iterable,
    collections.abc.Collection,
    collections.abc.Set,
)
_SEQUENCE_WORDS = re.compile(
    r"^(Sequence|Iterable|Collection|list|tuple|set|frozenset|List|Tuple)\["
)


def takes_names(cls: type[Agent], parameter: str) -> bool:
    """Whether ``parameter`` of ``cls``'s constructor is a collection that a bare string
    must not stand for (``kinds = "golden_ore"`` would be read as its letters): its
    annotation is a sequence type without ``str`` beside it, or, unannotated, its
    default is a tuple or list."""
    for klass in cls.__mro__:
        init = klass.__dict__.get("__init__")
        if init is None:
            continue
        found = inspect.signature(init).parameters.get(parameter)
        if found is None:
            continue
        try:
            annotation = typing.get_type_hints(init).get(parameter, found.annotation)
        except Exception:  # names only a type checker sees
            annotation = found.annotation
        if annotation is inspect.Parameter.empty:
            return isinstance(found.default, tuple | list)
        return _is_collection(annotation)
    return False


def _is_collection(annotation: object) -> bool:
    if isinstance(annotation, str):
        choices = [part.strip() for part in annotation.split("|")]
        return "str" not in choices and any(_SEQUENCE_WORDS.match(c) for c in choices)
    origin = typing.get_origin(annotation)
    if origin is typing.Union or origin is types.UnionType:
        choices = typing.get_args(annotation)
        return str not in choices and any(_is_collection(c) for c in choices)
    return (origin or annotation) in _SEQUENCE_ORIGINS


def names_of(agents: Iterable[Agent]) -> list[str]:
    return [agent.name for agent in agents]
