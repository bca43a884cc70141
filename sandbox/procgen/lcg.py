"""The linear congruential generator the thesis names: X(n+1) = (a·X(n) + c) mod m.

Constants are Numerical Recipes' (a = 1664525, c = 1013904223, m = 2^32): a full period, and
trivial to port to the intro's C++ so that it rebuilds the same ships from the same seeds.
"""

from __future__ import annotations

from collections.abc import Sequence

A = 1664525
C = 1013904223
M = 2**32


class Lcg:
    """A seeded stream of pseudo-random numbers; the same seed gives the same stream."""

    def __init__(self, seed: int) -> None:
        # One scrambling step so that neighbouring seeds do not start with neighbouring draws.
        self.state = (int(seed) * 2654435761 + C) % M
        self.next_u32()

    def next_u32(self) -> int:
        """The next 32-bit state."""
        self.state = (A * self.state + C) % M
        return self.state

    def random(self) -> float:
        """Uniform in [0, 1), from the high 24 bits (the low bits of an LCG are weak)."""
        return (self.next_u32() >> 8) / float(1 << 24)

    def uniform(self, low: float, high: float) -> float:
        """Uniform in [low, high)."""
        return low + (high - low) * self.random()

    def integer(self, low: int, high: int) -> int:
        """Uniform integer in [low, high], both ends included."""
        return low + min(int(self.random() * (high - low + 1)), high - low)

    def chance(self, probability: float) -> bool:
        """True with the given probability."""
        return self.random() < probability

    def pick(self, weights: Sequence[float]) -> int:
        """An index drawn with probability proportional to `weights` (not all zero)."""
        total = sum(weights)
        target = self.random() * total
        for index, weight in enumerate(weights):
            target -= weight
            if target < 0 and weight > 0:
                return index
        return max(i for i, w in enumerate(weights) if w > 0)
