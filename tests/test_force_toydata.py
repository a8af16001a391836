"""Constructed force data for the force-synergy tests (no tests of its own here).

Each grasp type has a known set of pads in contact; forces ramp up smoothly from 0 N at first
contact to a per-type stable level, with trial-to-trial amplitude variation and small noise.
"""

import numpy as np

TOY_TYPES = {
    "palmar pinch": [0, 2],
    "tripod": [0, 2, 3, 5],
    "power small diameter": [0, 2, 3, 4, 5, 6, 8, 9, 10, 11],
    "lateral": [0, 2, 3, 7, 9, 10],
}


def toy_profile(n_time):
    """Known time profile of every contact force: smoothstep from 0 to 1."""
    u = np.linspace(0.0, 1.0, n_time)
    return u * u * (3 - 2 * u)


def make_sequences(n_per_type=12, n_time=30, seed=0, noise_n=0.05):
    """Return (sequences (n, n_time, 18) N, labels (n,))."""
    rng = np.random.default_rng(seed)
    prof = toy_profile(n_time)
    seqs, labels = [], []
    for k, (g, pads) in enumerate(TOY_TYPES.items()):
        level = np.zeros(18)
        level[pads] = 3.0 + 2.0 * np.arange(len(pads)) / len(pads) + k
        for _ in range(n_per_type):
            amp = level * rng.uniform(0.8, 1.2)
            f = prof[:, None] * amp[None] + noise_n * np.abs(rng.standard_normal((n_time, 18)))
            seqs.append(f)
            labels.append(g)
    return np.asarray(seqs), np.asarray(labels)
