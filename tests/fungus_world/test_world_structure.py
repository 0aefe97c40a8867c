"""The testbed's shape, read from its imports: no two of its modules import each other,
directly or around a loop, type-checking and deferred imports counted (a host and its
records, a scenario and its oracle each declare what they read of the other instead)."""

from __future__ import annotations


def test_no_two_testbed_modules_import_each_other(circles_of):
    assert circles_of("fungus_world") == []


def test_the_check_sees_a_loop_of_type_only_and_deferred_imports(circles_of, tmp_path):
    package = tmp_path / "loop"
    package.mkdir()
    (package / "__init__.py").write_text("from loop.a import A\n")
    (package / "a.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from loop.b import B\nA = 1\n"
    )
    (package / "b.py").write_text("def f():\n    from loop.a import A\n")
    (package / "c.py").write_text("from loop.a import A\n")
    assert circles_of("loop", tmp_path) == [["loop.a", "loop.b"]]
