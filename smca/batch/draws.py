"""Small bounded integers drawn from the robots' own generators, as ``rng.integers(n)``
draws them, without the cost of the call.

``Generator.integers(n)`` for a small ``n`` is Lemire's bounded draw on the bit
generator's 32-bit output (numpy's ``buffered_bounded_lemire_uint32``: one 32-bit word
times ``n``, the high half the result, the low half deciding a rare redraw), and
``n = 1`` draws nothing. Its Python call costs several times the draw, and a batch
decision makes a few thousand a run (the wanderers' turns, the guards' ties). Here the
bit generator's own ``next_uint32`` (numpy's documented ``bitgen_t`` of
``BitGenerator.capsule``) is called directly, so the words come from the generator's
state, halves it keeps for the next 32-bit draw included, in the same order: every
number equals the one ``rng.integers(n)`` returns. Where the C interface cannot be
reached, ``rng.integers`` itself draws.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable, Iterable
from itertools import repeat

import numpy as np

_WORD = 1 << 32
_LOW = _WORD - 1


_BITGEN_HEAD = ctypes.c_void_p * 3
"""The first fields of numpy's ``bitgen_t`` (``numpy/random/bitgen.h``): ``state``,
``next_uint64``, ``next_uint32``."""

_NEXT_UINT32 = ctypes.CFUNCTYPE(ctypes.c_uint32, ctypes.c_void_p)
_FUNCTIONS: dict[int, Callable[[int], int]] = {}
"""One ctypes function per distinct ``next_uint32`` (one per bit generator class)."""
_WORDS: dict[int, tuple[object, Callable[[int], int], int]] = {}
"""id(bit generator) -> (the bit generator, its ``next_uint32``, its state's address).
The entry holds the bit generator, so its id is not reused while the entry stands."""
_MAX_KEPT = 1 << 14

try:
    _capsule_pointer = ctypes.pythonapi.PyCapsule_GetPointer
    _capsule_pointer.restype = ctypes.c_void_p
    _capsule_pointer.argtypes = (ctypes.py_object, ctypes.c_char_p)
except (AttributeError, OSError):  # no CPython C API to call
    _capsule_pointer = None


def _head_of(bits: np.random.BitGenerator) -> _BITGEN_HEAD | None:
    if _capsule_pointer is None:
        return None
    try:
        return _BITGEN_HEAD.from_address(_capsule_pointer(bits.capsule, b"BitGenerator"))
    except (AttributeError, TypeError, ValueError):
        return None


def state_address(bits: np.random.BitGenerator) -> int | None:
    """The address of the state ``bits`` keeps (``bitgen_t.state``), or ``None`` where
    the C interface cannot be reached."""
    head = _head_of(bits)
    return None if head is None else head[0]


def _words_of(bits: np.random.BitGenerator) -> tuple[object, Callable[[int], int], int] | None:
    """The entry of :data:`_WORDS` for ``bits`` (made now), or ``None``."""
    head = _head_of(bits)
    if head is None:
        return None
    state, pointer = head[0], head[2]
    function = _FUNCTIONS.get(pointer)
    if function is None:
        function = _FUNCTIONS[pointer] = _NEXT_UINT32(pointer)
    if len(_WORDS) >= _MAX_KEPT:
        _WORDS.clear()
    entry = _WORDS[id(bits)] = (bits, function, state)
    return entry


def integer(rng: np.random.Generator, n: int) -> int:
    """``int(rng.integers(n))`` for ``1 <= n < 2**32``, drawn alike."""
    return integers((rng,), n)[0]


def integers(generators: Iterable[np.random.Generator], bounds: int | Iterable[int]) -> list[int]:
    """``[int(rng.integers(n)) for rng, n in zip(generators, bounds)]`` (one bound for
    all when ``bounds`` is an int; each ``1 <= n < 2**32``), drawn in that order."""
    if isinstance(bounds, int):
        pairs = zip(generators, repeat(bounds), strict=False)  # one bound for all
    else:
        pairs = zip(generators, bounds, strict=True)
    out = []
    known = _WORDS.get
    for rng, n in pairs:
        if n == 1:
            out.append(0)  # numpy draws nothing for a range of one
            continue
        bits = rng.bit_generator
        entry = known(id(bits))
        if entry is None or entry[0] is not bits:
            entry = _words_of(bits)
            if entry is None:
                out.append(int(rng.integers(n)))
                continue
        next_word, state = entry[1], entry[2]
        scaled = next_word(state) * n
        if scaled & _LOW < n:  # Lemire's rejection, rare: below (2**32 - n) % n
            threshold = (_WORD - n) % n
            while scaled & _LOW < threshold:
                scaled = next_word(state) * n
        out.append(scaled >> 32)
    return out
