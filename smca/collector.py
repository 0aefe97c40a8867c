"""Python's cyclic garbage collector held off over a stretch of work that makes and frees
many objects, such as one cycle of a world.

A cycle of a thousand robots makes a few objects per robot and frees as many by the
cycle's end. The collector, counting allocations, would otherwise run several times
inside the cycle, and each of its full passes walks every object the process holds:
in a process that has imported torch, about 200,000 of them, all alive. Held off, it
runs at its next chance after the cycle, and finds there what it would have found in it.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def collector_paused() -> Iterator[None]:
    """The collector off for the ``with`` block, and back on after it if it was on (a
    block inside another, or a caller who turned it off, changes nothing). The switch is
    the process's: another thread's garbage also waits for the block's end."""
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()
