"""Where the module of a config's ``"module:Class"`` agent may come from.

Naming a module in a mind config imports it, and importing a module runs its top-level
code, as any Python import does. So the module is looked up before it is imported, and
only two places count: the working directory (a ``.py`` file or a package there) and
the installed packages. A path, a relative name, a module of the standard library, or a
module found only elsewhere on ``sys.path`` is refused with nothing imported. The working
directory counts the same under ``python -m smca`` (where Python puts it on ``sys.path``)
and under the ``smca`` console script (where it does not).
"""

from __future__ import annotations

import importlib
import importlib.machinery
import importlib.metadata
import importlib.util
import keyword
import os
import sys
from functools import lru_cache
from pathlib import Path
from types import ModuleType

from smca.core import MindError
from smca.core.errors import AGENT_FAILURES


@lru_cache(maxsize=1)
def _installed_top_levels() -> frozenset[str]:
    return frozenset(importlib.metadata.packages_distributions())


def _on_path(folder: Path) -> bool:
    for entry in sys.path:
        try:
            if Path(entry or os.curdir).resolve() == folder:
                return True
        except OSError:
            continue
    return False


def import_agent_module(module: str, spec: str, what: str = "agent type") -> ModuleType:
    """Import ``module`` (of the agent type ``spec``, or the ``what`` it names: a learner
    kind) if it lives in the working directory or an installed package; raise
    :class:`MindError` with a hint otherwise."""
    parts = module.split(".")
    if not all(part.isidentifier() and not keyword.iskeyword(part) for part in parts):
        raise MindError(
            f"{what} {spec!r}: {module!r} is not a module name; write package.module:Class "
            "(paths and relative names are not imported)"
        )
    top = parts[0]
    if top in sys.stdlib_module_names:
        raise MindError(
            f"{what} {spec!r}: {top!r} is a module of the Python standard library, "
            "which holds no smca agents (nothing was imported)"
        )
    if top in sys.modules:
        return _import(module, spec, what)
    here = Path.cwd().resolve()
    if importlib.machinery.PathFinder.find_spec(top, [str(here)]) is not None:
        if not _on_path(here):
            sys.path.insert(0, str(here))
        return _import(module, spec, what)
    if top in _installed_top_levels():
        return _import(module, spec, what)
    elsewhere = importlib.util.find_spec(top)
    if elsewhere is not None:
        where = elsewhere.origin or ", ".join(elsewhere.submodule_search_locations or [])
        raise MindError(
            f"{what} {spec!r}: module {top!r} is at {where}, neither in the working "
            f"directory ({here}) nor an installed package; run smca from its folder, or "
            "install it (pip install -e)"
        )
    raise MindError(
        f"{what} {spec!r}: no module {top!r} in the working directory ({here}) or among "
        f"the installed packages; run smca from the folder that holds {top}.py, or install "
        "the package that provides it"
    )


def _import(module: str, spec: str, what: str) -> ModuleType:
    try:
        return importlib.import_module(module)
    except ImportError as error:
        raise MindError(f"{what} {spec!r} cannot be imported: {error}") from None
    except AGENT_FAILURES as error:  # the module's own code failed while it was imported
        raise MindError(
            f"{what} {spec!r}: importing {module!r} raised {type(error).__name__}: {error}"
        ) from None
