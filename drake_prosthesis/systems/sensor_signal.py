"""Building blocks of the sensor systems: seeded counter-based noise and frame filters.

Noise
-----
A sensor's noise at sample ``k`` must be a function of (seed, stream, k) only, so that a Drake
context can be cloned, reset or re-simulated and produce the same readings. Drawing from one
``np.random.Generator`` inside an update would tie the noise to the number of calls instead.
Draws are made in blocks of 1024 samples (one Philox generator per block) and cached.

Filters
-------
:class:`FrameFilter` runs a Butterworth (second-order sections) filter over a frame of N samples
with two small matrix products per section, from state-space matrices precomputed for N. A
``scipy.signal.sosfilt`` call costs ~100 us of argument handling even for one sample; this costs
a few us, which matters for systems updated at 100 Hz - 1 kHz inside a simulation.
"""

from __future__ import annotations

import numpy as np
from scipy import signal

BLOCK = 1024
"""Samples per block of draws (one Philox generator each)."""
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

    def block(self, b: int) -> np.ndarray:
        """Draws of samples ``b * BLOCK`` to ``(b + 1) * BLOCK - 1``, shape (BLOCK, width); do not modify."""
        got = self._cache.get(b)
        if got is None:
            gen = np.random.Generator(np.random.Philox(key=self._key, counter=[b + _OFFSET, 0, 0, 0]))
            got = (gen.standard_normal((BLOCK, self._width)) if self._kind == "normal"
                   else gen.random((BLOCK, self._width)))
            if len(self._cache) > 8:
                self._cache.clear()
            self._cache[b] = got
        return got

    def at(self, k: int) -> np.ndarray:
        """Draws of sample ``k``, shape (width,)."""
        b, i = divmod(int(k), BLOCK)
        return self.block(b)[i]

    def constant(self) -> np.ndarray:
        """Draws that do not change with time (e.g. a sensor's bias), shape (width,)."""
        gen = np.random.Generator(np.random.Philox(key=self._key, counter=[0, 1, 0, 0]))
        return gen.standard_normal(self._width) if self._kind == "normal" else gen.random(self._width)


class FrameFilter:
    """A linear filter (second-order sections) applied to fixed-length frames, state in a vector.

    Parameters
    ----------
    sos : ndarray, shape (n_sections, 6)
        As from ``scipy.signal.butter(..., output="sos")``.
    frame_len : int
        Samples per frame (other lengths work too, at the cost of building their matrices once).
    channels : int
        Independent channels filtered alike.

    Notes
    -----
    The state is each section's 2-vector of its controllable canonical realisation
    (``scipy.signal.tf2ss``), for every channel: ``n_sections * 2 * channels`` numbers. From zero
    state the output equals ``scipy.signal.sosfilt``.
    """

    def __init__(self, sos: np.ndarray, frame_len: int, channels: int):
        self.sos = np.asarray(sos, float)
        self.channels = int(channels)
        self._ss = []
        for sec in self.sos:
            A, B, C, D = signal.tf2ss(sec[:3], sec[3:])
            self._ss.append((A, B, C, D))
        self._mats: dict[int, list] = {}
        self._matrices(int(frame_len))
        self.size = len(self._ss) * 2 * self.channels

    def _matrices(self, N: int) -> list:
        got = self._mats.get(N)
        if got is None:
            got = []
            for A, B, C, D in self._ss:
                n = A.shape[0]
                powers = [np.eye(n)]
                for _ in range(N):
                    powers.append(A @ powers[-1])
                obs = np.vstack([C @ powers[k] for k in range(N)])                 # (N, n)
                h = [float((C @ powers[k] @ B)[0, 0]) for k in range(N)]          # Markov parameters
                toe = np.zeros((N, N))
                for k in range(N):
                    toe[k, k] = D[0, 0]
                    for j in range(k):
                        toe[k, j] = h[k - j - 1]
                ctrl = np.hstack([powers[N - 1 - j] @ B for j in range(N)])         # (n, N)
                got.append((obs, toe, powers[N], ctrl))
            self._mats[N] = got
        return got

    def zero_state(self) -> np.ndarray:
        """State of a filter at rest, shape (size,)."""
        return np.zeros(self.size)

    def steady_state(self, u: np.ndarray) -> np.ndarray:
        """State after a constant input ``u`` (channels,) has been applied forever."""
        u = np.asarray(u, float).reshape(1, self.channels)
        out = []
        for A, B, C, D in self._ss:
            x = np.linalg.solve(np.eye(A.shape[0]) - A, B @ u)    # (2, channels)
            out.append(x)
            u = C @ x + D * u
        return np.concatenate([x.ravel() for x in out])

    def run(self, U: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Filter a frame ``U`` (N, channels); return the output (N, channels) and the new state."""
        Y = np.asarray(U, float)
        mats = self._matrices(len(Y))
        X = state.reshape(len(self._ss), 2, self.channels)
        new = np.empty_like(X)
        for i, (obs, toe, AN, ctrl) in enumerate(mats):
            x = X[i]
            new[i] = AN @ x + ctrl @ Y
            Y = obs @ x + toe @ Y
        return Y, new.ravel()
