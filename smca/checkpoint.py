"""Whole-mind checkpoints: what minds learned, saved atomically and loaded without pickle.

A checkpoint is a zip archive holding ``manifest.json`` (format, version, and for each
mind its agents, their tunable parameters and K-lines) and one member per learner in
the learner's own pickle-free format. Loading checks the format version and that the
minds match the checkpoint agent for agent, then rebuilds every learner with its own
``load``; nothing in the file is ever executed. Everything is read within the limits of
:mod:`smca.limits` (file size, bytes decompressed, array sizes, nesting), and what no
run writes is refused: a learner of other shapes, a setting its agent refuses, NaN in
a table. A team checkpoint holds one mind per robot; a single-mind checkpoint loads
into any number of robots.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from collections import Counter
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from smca.core import Mind
from smca.files import BoundedZip, InputFileError, OutputError, atomic_write, parse_json
from smca.learning.agent import LearningAgent
from smca.learning.checkpoint import CheckpointError
from smca.learning.registry import kind_of, learner_class_named

FORMAT = "smca.mind"
VERSION = 1


def _jsonable(value: Any) -> Any:
    try:
        return json.loads(json.dumps(value))
    except (TypeError, ValueError):
        if hasattr(value, "model_dump"):
            return value.model_dump(mode="json")
        return None


def _learner_bytes(learner: Any) -> bytes:
    try:
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / "learner"
            learner.save(path)
            return path.read_bytes()
    except OutputError as error:  # staged in the temporary folder, which is full
        reason = str(error).rpartition(": not written: ")[2]
        raise OutputError(
            f"the learner data could not be staged in {tempfile.gettempdir()}: {reason}"
        ) from None


def _describe(mind: Mind, index: int, archive: zipfile.ZipFile) -> dict[str, Any]:
    agents: dict[str, Any] = {}
    for agent in mind.agents():
        entry: dict[str, Any] = {
            "class": type(agent).__name__,
            "level": agent.level,
            "parameters": {k: _jsonable(v) for k, v in agent.parameters().items()},
        }
        klines = getattr(agent, "klines", None)
        if isinstance(klines, dict):
            entry["klines"] = [[list(sig), dict(line)] for sig, line in klines.items()]
        if isinstance(agent, LearningAgent):
            member = f"minds/{index}/learners/{agent.name}"
            archive.writestr(member, _learner_bytes(agent.learner))
            entry["learner"] = {
                "class": type(agent.learner).__name__,
                "kind": kind_of(agent.learner),
                "member": member,
            }
        agents[agent.name] = entry
    return {"name": mind.name, "levels": mind.levels, "agents": agents}


def save_minds(minds: Sequence[Mind], path: str | os.PathLike[str]) -> None:
    """Write the minds' learned state to ``path`` atomically (the old file survives a crash)."""
    if not minds:
        raise ValueError("nothing to save: no minds")

    def write(handle) -> None:
        with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            manifest = {"format": FORMAT, "version": VERSION, "minds": []}
            for index, mind in enumerate(minds):
                manifest["minds"].append(_describe(mind, index, archive))
            archive.writestr("manifest.json", json.dumps(manifest, indent=1))

    try:
        atomic_write(path, write)
    except OutputError as error:
        if str(error).startswith(f"{path}:"):
            raise
        raise OutputError(f"{path}: not written: {error}") from None


def _read_manifest(archive: BoundedZip, source: str) -> dict[str, Any]:
    if "manifest.json" not in archive:
        raise CheckpointError(f"{source}: not an smca mind checkpoint (no manifest)")
    manifest = parse_json(archive.read("manifest.json", "max_config_bytes"), f"{source}: manifest")
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise CheckpointError(f"{source}: not an smca mind checkpoint")
    if type(manifest.get("version")) is not int or manifest["version"] != VERSION:
        raise CheckpointError(
            f"{source}: checkpoint version {manifest.get('version')!r} is not supported "
            f"(this smca reads version {VERSION})"
        )
    if not isinstance(manifest.get("minds"), list) or not manifest["minds"]:
        raise CheckpointError(f"{source}: the checkpoint holds no minds")
    if not all(isinstance(entry, dict) for entry in manifest["minds"]):
        raise CheckpointError(f"{source}: a mind entry is not a table")
    return manifest


def _check_match(mind: Mind, saved: dict[str, Any], source: str) -> None:
    agents = saved.get("agents")
    if not isinstance(agents, dict):
        raise CheckpointError(f"{source}: a mind entry has no agents")
    ours = {a.name: type(a).__name__ for a in mind.agents()}
    theirs = {
        name: entry.get("class") if isinstance(entry, dict) else None
        for name, entry in agents.items()
    }
    if ours != theirs:
        missing = sorted(set(theirs) - set(ours))
        extra = sorted(set(ours) - set(theirs))
        detail = (
            ", ".join(
                part
                for part in (
                    f"missing here: {', '.join(missing)}" if missing else "",
                    f"not in the checkpoint: {', '.join(extra)}" if extra else "",
                )
                if part
            )
            or "agent classes differ"
        )
        raise CheckpointError(
            f"{source}: the checkpoint is of mind {saved.get('name')!r}, which differs from "
            f"the {mind.name!r} mind ({detail})"
        )


_INTERFACE = ("kind", "n_actions", "quantiser", "observation_size", "obs_offset", "obs_scale")
"""Config fields that bind a learner to its agent's observations and options."""


class _Staged:
    """Learner members copied out of the archive for their learners' ``load``: each one
    once per load, however many robots load it, and only when a learner needs it."""

    def __init__(self, archive: BoundedZip, folder: str) -> None:
        self.archive, self.folder = archive, Path(folder)
        self.paths: dict[str, Path] = {}

    def path(self, member: str, member_names: Callable[[str], bool] | None = None) -> Path:
        """Where ``member`` is copied; with ``member_names`` (its learner's
        ``CHECKPOINT_MEMBERS``), an inner member no save writes stops the copy."""
        if member not in self.paths:
            path = self.folder / f"learner{len(self.paths)}"
            self.archive.extract(member, path, member_names)
            self.paths[member] = path
        return self.paths[member]


def _load_learner(staged: _Staged, entry: dict[str, Any], current: Any, source: str) -> Any:
    cls = learner_class_named(entry.get("class"))
    if cls is None:
        raise CheckpointError(
            f"{source}: unknown learner class {entry.get('class')!r}; a learner of your own "
            f"must be registered (smca.learning.register_learner) before loading"
        )
    member = entry.get("member")
    if not isinstance(member, str) or member not in staged.archive:
        raise CheckpointError(f"{source}: learner data {member!r} is missing")
    try:
        path = staged.path(member, getattr(cls, "CHECKPOINT_MEMBERS", None))
    except InputFileError as error:
        detail = str(error).removeprefix(f"{staged.archive.source}: member {member!r}: ")
        raise CheckpointError(
            f"{source}: {member}: cannot read {cls.__name__} data: {detail}"
        ) from None
    try:
        learner = cls.load(path)
    except CheckpointError as error:
        detail = str(error).replace(f" {path}", "")
        raise CheckpointError(f"{source}: {member}: {detail}") from None
    _check_fits(learner, current, f"{source}: {member}")
    return learner


def _check_fits(learner: Any, current: Any, where: str) -> None:
    """The loaded learner must act on this agent's observations and options."""
    if learner.n_actions != current.n_actions:
        raise CheckpointError(
            f"{where}: a learner of {learner.n_actions} actions, this agent has {current.n_actions}"
        )
    ours, theirs = getattr(current, "config", None), getattr(learner, "config", None)
    for field in _INTERFACE:
        if hasattr(ours, field) and getattr(ours, field) != getattr(theirs, field, None):
            raise CheckpointError(
                f"{where}: its {field} differs from this mind's learner config "
                "(a checkpoint of another mind or config)"
            )


def _klines(value: Any, where: str, agent: Any) -> dict[tuple[str, ...], Counter]:
    """K-lines as the agent keeps them; with the agent's ``kline_vocabulary()``, only
    signatures it can meet and controllers it has (no more lines than a run makes)."""
    lines: dict[tuple[str, ...], Counter] = {}
    if not isinstance(value, list):
        raise CheckpointError(f"{where}: malformed K-lines")
    vocabulary = getattr(agent, "kline_vocabulary", None)
    signatures, controllers = vocabulary() if callable(vocabulary) else (None, None)
    if signatures is not None and len(value) > len(signatures):
        raise CheckpointError(
            f"{where}: {len(value)} K-lines, more than the {len(signatures)} situations it has"
        )
    for item in value:
        if not (isinstance(item, list) and len(item) == 2):
            raise CheckpointError(f"{where}: malformed K-lines")
        signature, line = item
        if not (isinstance(signature, list) and all(isinstance(s, str) for s in signature)):
            raise CheckpointError(f"{where}: a K-line signature is not a list of names")
        if not isinstance(line, dict) or not all(
            isinstance(name, str) and type(count) is int and 0 <= count < 2**63
            for name, count in line.items()
        ):
            raise CheckpointError(f"{where}: a K-line is not a table of counts")
        if signatures is not None and tuple(signature) not in signatures:
            shown = repr(signature) if len(repr(signature)) <= 60 else repr(signature)[:57] + "..."
            raise CheckpointError(f"{where}: a K-line for {shown}, which no situation is")
        if controllers is not None and not set(line) <= controllers:
            unknown = repr(sorted(set(line) - controllers))
            unknown = unknown if len(unknown) <= 60 else unknown[:57] + "..."
            raise CheckpointError(f"{where}: a K-line names {unknown}, which it does not control")
        lines[tuple(signature)] = Counter(line)
    return lines


def _prepare(mind: Mind, saved: dict[str, Any], staged: _Staged, source: str):
    """Everything to put into ``mind``, read and checked, without touching it yet."""
    learners: dict[str, Any] = {}
    settings: list[tuple[str, str, Any]] = []
    klines: dict[str, dict] = {}
    for name, entry in saved["agents"].items():
        agent = mind.agent(name)
        if not isinstance(entry, dict):
            raise CheckpointError(f"{source}: the entry of agent {name!r} is not a table")
        if "learner" in entry:
            if not isinstance(agent, LearningAgent) or not isinstance(entry["learner"], dict):
                raise CheckpointError(f"{source}: {name!r} holds a learner here it does not")
            if entry["learner"].get("class") != type(agent.learner).__name__:
                raise CheckpointError(
                    f"{source}: {name!r} learned with {entry['learner'].get('class')}, "
                    f"this mind uses {type(agent.learner).__name__}"
                )
            learners[name] = _load_learner(staged, entry["learner"], agent.learner, source)
        parameters = entry.get("parameters") or {}
        if not isinstance(parameters, dict):
            raise CheckpointError(f"{source}: {name}: parameters are not a table")
        for key, value in parameters.items():
            if key in agent.tunable and value is not None:
                settings.append((name, key, tuple(value) if isinstance(value, list) else value))
        if "klines" in entry and hasattr(agent, "klines"):
            klines[name] = _klines(entry["klines"], f"{source}: {name}", agent)
    return learners, settings, klines


def _apply(mind: Mind, prepared, source: str) -> Callable[[], None]:
    """Put the prepared state into ``mind`` and return how to take it out again. A
    setting the agent refuses (its own checks, as for a mind config) undoes the rest."""
    learners, settings, klines = prepared
    undo: list[tuple[Any, str, Any]] = []

    def rollback() -> None:
        for agent, attribute, old in reversed(undo):
            setattr(agent, attribute, old)

    changes = [(name, "learner", learner) for name, learner in learners.items()]
    changes += settings
    changes += [(name, "klines", lines) for name, lines in klines.items()]
    for name, attribute, value in changes:
        agent = mind.agent(name)
        old = getattr(agent, attribute)
        try:
            setattr(agent, attribute, value)
        except (TypeError, ValueError) as error:
            rollback()
            detail = " ".join(str(error).split())
            raise CheckpointError(f"{source}: {name}.{attribute}: {detail}") from None
        undo.append((agent, attribute, old))
    return rollback


def load_minds(minds: Sequence[Mind], path: str | os.PathLike[str]) -> None:
    """Load learned state into ``minds`` (one saved mind per mind, or one for all).

    Raises :class:`CheckpointError` with one line for a missing, truncated, corrupt,
    wrong-version, mismatched or hostile file; the minds are changed only if the whole
    file checks out.
    """
    source = str(path)
    try:
        with (
            BoundedZip(path, "checkpoint", "max_checkpoint_bytes") as archive,
            tempfile.TemporaryDirectory() as folder,
        ):
            manifest = _read_manifest(archive, source)
            saved = manifest["minds"]
            if len(saved) not in (1, len(minds)):
                raise CheckpointError(
                    f"{source}: holds {len(saved)} minds, but {len(minds)} robots run here"
                )
            chosen = [saved[index if len(saved) > 1 else 0] for index in range(len(minds))]
            for mind, entry in zip(minds, chosen, strict=True):
                _check_match(mind, entry, source)
            staged = _Staged(archive, folder)
            prepared = [
                _prepare(mind, entry, staged, source)
                for mind, entry in zip(minds, chosen, strict=True)
            ]
    except InputFileError as error:
        raise CheckpointError(str(error)) from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError, KeyError) as error:
        raise CheckpointError(f"{source}: not a readable checkpoint ({error})") from None
    undo: list[Callable[[], None]] = []
    try:
        for mind, ready in zip(minds, prepared, strict=True):
            undo.append(_apply(mind, ready, source))
    except CheckpointError:
        for rollback in reversed(undo):
            rollback()
        raise
