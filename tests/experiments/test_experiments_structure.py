"""The experiments' shape, read from their imports: no two of their modules import each
other, directly or around a loop (type-checking and deferred imports counted)."""

from __future__ import annotations


def test_no_two_experiment_modules_import_each_other(imports_of, circles_of):
    graph = imports_of("experiments", imported_as="smca_experiments")
    assert graph.number_of_edges() > 0  # their imports are seen under the name they import as
    assert circles_of("experiments", imported_as="smca_experiments") == []
