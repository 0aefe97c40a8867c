"""``smca docs``: the API reference, built from the docstrings by pdoc into a folder of HTML.

Every public module of ``smca``, ``fungus_world`` and ``smca_experiments`` gets a page
(a module or package whose name starts with ``_`` is private and left out), so a new
module is in the reference without anyone listing it. pdoc is the ``docs`` extra
(``pip install -e ".[docs]"``) and is imported only here.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import warnings
from typing import Any

from rich.console import Console

from smca.cli.shell import InputError
from smca.files import check_output_folder

PACKAGES: tuple[str, ...] = ("smca", "fungus_world", "smca_experiments")
"""The packages the reference documents."""


def add_parser(commands: Any) -> None:
    docs = commands.add_parser("docs", help="build the API reference (HTML) from the docstrings")
    docs.add_argument(
        "--out", metavar="DIR", default="api", help="folder for the HTML (open DIR/index.html)"
    )
    docs.set_defaults(handler=build_docs)


def public_modules(packages: tuple[str, ...] = PACKAGES) -> list[str]:
    """Every public module of ``packages``, each package before its modules. A module that
    needs an extra that is not installed (``fungus_world.envs`` without gymnasium) is left
    out."""
    names: list[str] = []
    for package_name in packages:
        package = importlib.import_module(package_name)
        names.append(package_name)
        found = pkgutil.walk_packages(package.__path__, prefix=f"{package_name}.", onerror=str)
        for info in found:
            parts = info.name.split(".")
            if any(part.startswith("_") for part in parts):
                continue
            try:
                importlib.import_module(info.name)
            except ImportError:
                continue
            names.append(info.name)
    return names


def build_docs(args: argparse.Namespace, console: Console) -> int:
    try:
        import pdoc
        import pdoc.render
    except ImportError:
        raise InputError('smca docs needs pdoc: pip install -e ".[docs]"') from None
    out = check_output_folder(args.out, "API reference")
    modules = public_modules()
    pdoc.render.configure(docformat="google", show_source=False)
    with warnings.catch_warnings(record=True) as notes:
        # pdoc notes names it cannot resolve (lazy exports, annotations behind
        # TYPE_CHECKING); each is documented in the module that defines it.
        warnings.simplefilter("always")
        pdoc.pdoc(*modules, output_directory=out)
    pages = sum(1 for _ in out.rglob("*.html"))
    console.print(
        f"wrote the API reference of {len(modules)} modules ({pages} pages) to "
        f"{out}/index.html; pdoc left {len(notes)} names unresolved",
        markup=False,
        highlight=False,
    )
    return 0
