"""The benchmarks' shape, read from their imports: no two of their modules import each
other, directly or around a loop (type-checking and deferred imports counted)."""

from __future__ import annotations


def test_no_two_benchmark_modules_import_each_other(circles_of):
    assert circles_of("benchmarks") == []
