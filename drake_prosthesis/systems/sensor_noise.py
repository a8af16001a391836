"""Seeded, counter-based noise for sensor systems.

A sensor's noise at sample ``k`` must be a function of (seed, stream, k) only, so that a Drake
context can be cloned, reset or re-simulated and produce the same readings. Drawing from one
``np.random.Generator`` inside an update would tie the noise to the number of calls instead.
Draws are made in blocks of 1024 samples (one Philox generator per block) and cached.
"""

from __future__ import annotations

import numpy as np

_BLOCK = 1024
_OFFSET = 1 << 20  # keeps counters non-negative for samples at small negative indices


class CounterNoise:
    """Standard-normal (or uniform) draws indexed by sample number.

    Parameters
    ----------
    seed : int
        User seed.
    stream : int
        Distinguishes independent streams of one system (e.g. noise vs. dropout).
    width : int
        Draws per sample.
    kind : str
        ``"normal"`` or ``"uniform"`` (on [0, 1)).
    """

    def __init__(self, seed: int, stream: int, width: int, kind: str = "normal"):
        if kind not in ("normal", "uniform"):
            raise ValueError(f"kind must be 'normal' or 'uniform', got {kind!r}")
        self._key = [int(seed) & 0xFFFFFFFFFFFFFFFF, int(stream) & 0xFFFFFFFFFFFFFFFF]
        self._width = int(width)
        self._kind = kind
        self._cache: dict[int, np.ndarray] = {}

    def _block(self, b: int) -> np.ndarray:
        got = self._cache.get(b)
        if got is None:
            gen = np.random.Generator(np.random.Philox(key=self._key, counter=[b + _OFFSET, 0, 0, 0]))
            got = (gen.standard_normal((_BLOCK, self._width)) if self._kind == "normal"
                   else gen.random((_BLOCK, self._width)))
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[b] = got
        return got

    def at(self, k: int) -> np.ndarray:
        """Draws of sample ``k``, shape (width,)."""
        b, i = divmod(int(k), _BLOCK)
        return self._block(b)[i]

    def constant(self) -> np.ndarray:
        """Draws that do not change with time (e.g. a sensor's bias), shape (width,)."""
        gen = np.random.Generator(np.random.Philox(key=self._key, counter=[0, 1, 0, 0]))
        return gen.standard_normal(self._width) if self._kind == "normal" else gen.random(self._width)
