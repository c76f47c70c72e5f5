# SPDX-License-Identifier: MIT
"""The L1's hit and miss rule (rtl/mem/tni_l1.v), as a reference for its bench.

A read-only, set-associative cache looked up in arrival order: a request hits
when its line's tag sits in a valid way of its set; a miss allocates the set's
round-robin victim way at once (so a later request to that line hits, also while
the fill is still on its way: a line is fetched once) and advances the victim.
A bypass request looks nothing up and counts as neither.  The RTL registers the
lookup's outcome a cycle later and forwards it to the next lookup, which makes it
equal to this sequential rule.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class L1Model:
    rec_bytes: int          # REC_BITS / 8
    line_recs: int = 1      # LINE_RECS
    sets: int = 64          # SETS
    ways: int = 4           # WAYS
    hits: int = 0
    misses: int = 0
    _tags: list = field(default_factory=list, repr=False)
    _victim: list = field(default_factory=list, repr=False)

    def __post_init__(self):
        for name in ("rec_bytes", "line_recs", "sets", "ways"):
            v = getattr(self, name)
            if v < 1 or v & (v - 1):
                raise ValueError(f"L1Model: {name} = {v} is not a power of two")
        self._tags = [[None] * self.ways for _ in range(self.sets)]
        self._victim = [0] * self.sets

    @property
    def line_bytes(self) -> int:
        return self.rec_bytes * self.line_recs

    def line_of(self, addr: int) -> int:
        """The byte address of the line that holds addr."""
        return addr // self.line_bytes * self.line_bytes

    def lookup(self, addr: int) -> bool:
        """One request in arrival order: True on a hit; a miss allocates its way."""
        line = addr // self.line_bytes
        s, tag = line % self.sets, line // self.sets
        ways = self._tags[s]
        if tag in ways:
            self.hits += 1
            return True
        ways[self._victim[s]] = tag
        self._victim[s] = (self._victim[s] + 1) % self.ways
        self.misses += 1
        return False
