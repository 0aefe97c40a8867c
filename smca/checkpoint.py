"""Whole-mind checkpoints: what minds learned, saved atomically and loaded without pickle.

A checkpoint is a zip archive holding ``manifest.json`` (format, version, and for each
mind its agents, their tunable parameters and K-lines) and one member per learner in
the learner's own pickle-free format. Loading checks the format version and that the
minds match the checkpoint agent for agent, then rebuilds every learner with its own
``load``; nothing in the file is ever executed. A team checkpoint holds one mind per
robot; a single-mind checkpoint loads into any number of robots.
"""

from __future__ import annotations

import io
import json
import os
import tempfile
import zipfile
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from smca.core import Mind
from smca.learning.agent import LearningAgent
from smca.learning.checkpoint import CheckpointError, atomic_write
from smca.learning.registry import kind_of, learner_class_named

FORMAT = "smca.mind"
VERSION = 1
MAX_MEMBER_BYTES = 512 * 1024 * 1024


def _jsonable(value: Any) -> Any:
    try:
        return json.loads(json.dumps(value))
    except (TypeError, ValueError):
        if hasattr(value, "model_dump"):
            return value.model_dump(mode="json")
        return None


def _learner_bytes(learner: Any) -> bytes:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "learner"
        learner.save(path)
        return path.read_bytes()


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

    atomic_write(path, write)


def _read_manifest(archive: zipfile.ZipFile, source: str) -> dict[str, Any]:
    try:
        raw = archive.read("manifest.json")
    except KeyError:
        raise CheckpointError(f"{source}: not an smca mind checkpoint (no manifest)") from None
    try:
        manifest = json.loads(raw)
    except ValueError:
        raise CheckpointError(f"{source}: the manifest is not valid JSON") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise CheckpointError(f"{source}: not an smca mind checkpoint")
    if manifest.get("version") != VERSION:
        raise CheckpointError(
            f"{source}: checkpoint version {manifest.get('version')!r} is not supported "
            f"(this smca reads version {VERSION})"
        )
    if not isinstance(manifest.get("minds"), list) or not manifest["minds"]:
        raise CheckpointError(f"{source}: the checkpoint holds no minds")
    return manifest


def _check_match(mind: Mind, saved: dict[str, Any], source: str) -> None:
    agents = saved.get("agents")
    if not isinstance(agents, dict):
        raise CheckpointError(f"{source}: a mind entry has no agents")
    ours = {a.name: type(a).__name__ for a in mind.agents()}
    theirs = {name: entry.get("class") for name, entry in agents.items()}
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


def _load_learner(archive: zipfile.ZipFile, entry: dict[str, Any], source: str) -> Any:
    cls = learner_class_named(entry.get("class"))
    if cls is None:
        raise CheckpointError(
            f"{source}: unknown learner class {entry.get('class')!r}; a learner of your own "
            f"must be registered (smca.learning.register_learner) before loading"
        )
    member = entry.get("member")
    try:
        info = archive.getinfo(member)
    except (KeyError, TypeError):
        raise CheckpointError(f"{source}: learner data {member!r} is missing") from None
    if info.file_size > MAX_MEMBER_BYTES:
        raise CheckpointError(f"{source}: learner data {member!r} is implausibly large")
    data = archive.read(info)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "learner"
        path.write_bytes(data)
        try:
            return cls.load(path)
        except CheckpointError as error:
            raise CheckpointError(f"{source}: {member}: {error}") from None


def _prepare(mind: Mind, saved: dict[str, Any], archive: zipfile.ZipFile, source: str):
    """Everything to put into ``mind``, read and checked, without touching it yet."""
    learners: dict[str, Any] = {}
    settings: list[tuple[str, str, Any]] = []
    klines: dict[str, dict] = {}
    for name, entry in saved["agents"].items():
        agent = mind.agent(name)
        if "learner" in entry:
            if not isinstance(agent, LearningAgent):
                raise CheckpointError(f"{source}: {name!r} holds a learner here it does not")
            if entry["learner"].get("class") != type(agent.learner).__name__:
                raise CheckpointError(
                    f"{source}: {name!r} learned with {entry['learner'].get('class')}, "
                    f"this mind uses {type(agent.learner).__name__}"
                )
            learners[name] = _load_learner(archive, entry["learner"], source)
        for key, value in (entry.get("parameters") or {}).items():
            if key in agent.tunable and value is not None:
                settings.append((name, key, tuple(value) if isinstance(value, list) else value))
        if "klines" in entry and hasattr(agent, "klines"):
            try:
                klines[name] = {tuple(sig): Counter(line) for sig, line in entry["klines"]}
            except (TypeError, ValueError):
                raise CheckpointError(f"{source}: {name}: malformed K-lines") from None
    return learners, settings, klines


def _apply(mind: Mind, prepared, source: str) -> None:
    learners, settings, klines = prepared
    for name, learner in learners.items():
        mind.agent(name).learner = learner
    for name, key, value in settings:
        try:
            setattr(mind.agent(name), key, value)
        except (TypeError, ValueError) as error:
            raise CheckpointError(f"{source}: {name}.{key}: {error}") from None
    for name, lines in klines.items():
        mind.agent(name).klines = lines


def load_minds(minds: Sequence[Mind], path: str | os.PathLike[str]) -> None:
    """Load learned state into ``minds`` (one saved mind per mind, or one for all).

    Raises :class:`CheckpointError` with one line for a missing, truncated, corrupt,
    wrong-version, mismatched or hostile file; the minds are changed only if the whole
    file checks out.
    """
    source = str(path)
    if not Path(path).is_file():
        raise CheckpointError(f"{source}: no such checkpoint file")
    try:
        data = Path(path).read_bytes()
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            manifest = _read_manifest(archive, source)
            saved = manifest["minds"]
            if len(saved) not in (1, len(minds)):
                raise CheckpointError(
                    f"{source}: holds {len(saved)} minds, but {len(minds)} robots run here"
                )
            chosen = [saved[index if len(saved) > 1 else 0] for index in range(len(minds))]
            for mind, entry in zip(minds, chosen, strict=True):
                _check_match(mind, entry, source)
            prepared = [
                _prepare(mind, entry, archive, source)
                for mind, entry in zip(minds, chosen, strict=True)
            ]
        for mind, ready in zip(minds, prepared, strict=True):
            _apply(mind, ready, source)
    except CheckpointError:
        raise
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError, KeyError) as error:
        raise CheckpointError(f"{source}: not a readable checkpoint ({error})") from None
