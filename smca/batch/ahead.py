"""The robots' PCG64 words drawn ahead, a block per generator, so that one batch call
draws for every row in a few numpy passes.

A batch decision of a thousand robots makes a Python call per robot and draw otherwise
(about 0.5 us each: 16% of a classic sweep's cycles at 10 worlds of 100 robots). Here
each generator's next :data:`WORDS` 64-bit words are read at once
(``PCG64.random_raw``), the draws are made from them in numpy exactly as numpy makes
them from the generator (``random()``: the word's top 53 bits; ``integers(n)``:
Lemire's bounded draw on 32-bit halves, the second half of a word kept for the next
32-bit draw, as PCG64 keeps it), and :meth:`WordsAhead.settle` gives the unread words
back (``PCG64.advance`` by minus their count, then the kept half restored): every
generator is then exactly where drawing the same numbers one by one would have left it.

Holding words ahead is only right while nobody else draws from those generators or looks
at them; a host holds them over a run without user code between its cycles and settles a
robot's generator before its mind hears of anything (its death, the run's end).
"""

from __future__ import annotations

import ctypes
from collections.abc import Sequence

import numpy as np

from smca.batch.draws import state_address

WORDS = 32
"""Words drawn ahead per generator and fill (256 bytes a robot; 16, 32 and 64 measured
within a few percent of each other, 32 the fastest: `classic_worlds_words_ahead.json`)."""

_LOW = np.uint64((1 << 32) - 1)
_SHIFT32 = np.uint64(32)
_SHIFT53 = np.uint64(11)
_WORD32 = np.uint64(1 << 32)
_TWO_M53 = 2.0**-53
_BACK = [(1 << 128) - k for k in range(WORDS + 1)]
"""``advance`` wraps its delta to 128 bits: ``_BACK[k]`` goes back ``k`` words."""


class _KeptHalf(ctypes.Structure):
    """PCG64's kept half in place: the fields ``has_uint32`` and ``uinteger`` that follow
    the state pointer of numpy's ``pcg64_state``."""

    _fields_ = (("has", ctypes.c_int), ("half", ctypes.c_uint32))


def _kept_half_of(bits: np.random.PCG64) -> _KeptHalf | None:
    """``bits``'s kept half in place (valid while ``bits`` lives), or ``None``."""
    address = state_address(bits)
    if address is None:
        return None
    return _KeptHalf.from_address(address + ctypes.sizeof(ctypes.c_void_p))


def _halves_probe() -> bool:
    """Whether the kept half reads and writes in place as PCG64's ``state`` dict says, in
    both of its states."""
    bits = np.random.PCG64(20261224)
    rng = np.random.Generator(bits)
    place = _kept_half_of(bits)
    if place is None:
        return False
    for _ in range(2):
        rng.integers(3)  # one 32-bit draw: keeps a half, then uses it
        state = bits.state
        if (place.has, place.half) != (state["has_uint32"], state["uinteger"]):
            return False
    place.has, place.half = 1, 12345
    return (bits.state["has_uint32"], bits.state["uinteger"]) == (1, 12345)


_FAST_HALVES = _halves_probe()


def kept_half(bits: np.random.PCG64, place: _KeptHalf | None = None) -> tuple[bool, int]:
    """The half word ``bits`` keeps (``has_uint32``: whether its next 32-bit draw takes
    it; ``uinteger``: it, or the last one taken); ``place``: its :func:`half_place`."""
    place = place if place is not None else half_place(bits)
    if place is not None:
        return bool(place.has), place.half
    state = bits.state
    return bool(state["has_uint32"]), int(state["uinteger"])


def keep_half(bits: np.random.PCG64, has: bool, half: int, place: _KeptHalf | None = None) -> None:
    """Set the half word ``bits`` keeps, as :func:`kept_half` reads it."""
    place = place if place is not None else half_place(bits)
    if place is not None:
        place.has, place.half = int(has), half
        return
    state = bits.state
    state["has_uint32"], state["uinteger"] = int(has), half
    bits.state = state


def half_place(bits: np.random.PCG64) -> _KeptHalf | None:
    """Where ``bits`` keeps its half word, to read and write in place (``None``: through
    its ``state`` dict, where the place is not the one :func:`_halves_probe` checked)."""
    return _kept_half_of(bits) if _FAST_HALVES else None


class WordsAhead:
    """Words drawn ahead for PCG64 generators (member ``i`` draws from
    ``bit_generators[i]``): the next words each has drawn and nobody has read yet, and the
    half word each keeps. Members are read in the order given, each once per call."""

    def __init__(self, bit_generators: Sequence[np.random.PCG64]) -> None:
        n = len(bit_generators)
        self.bit_generators = list(bit_generators)
        self.words = np.zeros((n, WORDS), dtype=np.uint64)
        self.read = np.full(n, WORDS, dtype=np.int64)
        """Per member, how many of its words are read (:data:`WORDS`: none left)."""
        self.touched = np.zeros(n, dtype=bool)
        """Members whose generator is ahead of their draws (filled since settled)."""
        self.has_half = np.zeros(n, dtype=bool)
        self.half = np.zeros(n, dtype=np.uint64)
        self._places: list[_KeptHalf | None] = [None] * n

    def next64(self, members: np.ndarray) -> np.ndarray:
        """Each member's next 64-bit word (``random_raw()``)."""
        read = self._ready(members)
        self.read[members] = read + 1
        return self.words[members, read]

    def random(self, members: np.ndarray) -> np.ndarray:
        """Each member's ``rng.random()``."""
        return (self.next64(members) >> _SHIFT53).astype(float) * _TWO_M53

    def next32(self, members: np.ndarray) -> np.ndarray:
        """Each member's next 32-bit word, as PCG64 draws it: the kept half if there is
        one, else the low half of a new word, its high half kept."""
        read = self._ready(members)
        has = self.has_half[members]
        out = np.where(has, self.half[members], 0)
        fresh = (~has).nonzero()[0]
        if fresh.size:
            who, at = members[fresh], read[fresh]
            word = self.words[who, at]
            self.read[who] = at + 1
            out[fresh] = word & _LOW
            self.half[who] = word >> _SHIFT32
        self.has_half[members] = ~has
        return out

    def integers(self, members: np.ndarray, bounds: np.ndarray) -> np.ndarray:
        """Each member's ``rng.integers(n)`` for its bound ``n`` (``1 <= n < 2**32``)."""
        bounds = np.asarray(bounds, dtype=np.uint64)
        out = np.zeros(members.size, dtype=np.int64)
        live = (bounds != 1).nonzero()[0]  # numpy draws nothing for a range of one
        if live.size == 0:
            return out
        who, n = members[live], bounds[live]
        scaled = self.next32(who) * n
        redo = (scaled & _LOW < n).nonzero()[0]  # Lemire's rejection, rare
        if redo.size:
            redo = redo[scaled[redo] & _LOW < (_WORD32 - n[redo]) % n[redo]]
        while redo.size:
            scaled[redo] = self.next32(who[redo]) * n[redo]
            redo = redo[scaled[redo] & _LOW < (_WORD32 - n[redo]) % n[redo]]
        out[live] = scaled >> _SHIFT32
        return out

    def settle(self, members: np.ndarray | None = None) -> None:
        """Give the unread words of ``members`` (all) back to their generators and
        restore the halves they keep: each generator is where the draws made so far
        leave it, and its next draw through here reads it afresh."""
        touched = self.touched if members is None else self.touched[members]
        who = touched.nonzero()[0] if members is None else members[touched]
        if who.size == 0:
            return
        known, places = self.bit_generators, self._places
        unread = (WORDS - self.read[who]).tolist()
        has_half, halves = self.has_half[who].tolist(), self.half[who].tolist()
        for i, back, has, half in zip(who.tolist(), unread, has_half, halves, strict=True):
            bits = known[i]
            bits.advance(_BACK[back])  # which also sets the kept half to (0, 0)
            if has or half:
                keep_half(bits, has, half, places[i])
        self.read[who] = WORDS
        self.touched[who] = False

    def _ready(self, members: np.ndarray) -> np.ndarray:
        """Each member's count of words read, after filling those with none left."""
        read = self.read[members]
        empty = (read >= WORDS).nonzero()[0]
        if empty.size:
            self._fill(members[empty])
            read[empty] = 0
            self.read[members[empty]] = 0
        return read

    def _fill(self, members: np.ndarray) -> None:
        """Draw the next words of ``members``, first reading the kept halves of those
        not drawn through here since settled."""
        known, places, words = self.bit_generators, self._places, self.words
        fresh = ~self.touched[members]
        for i, first in zip(members.tolist(), fresh.tolist(), strict=True):
            bits = known[i]
            if first:
                place = places[i]
                if place is None:
                    place = places[i] = half_place(bits)
                self.has_half[i], self.half[i] = kept_half(bits, place)
            words[i] = bits.random_raw(WORDS)
        self.touched[members] = True
