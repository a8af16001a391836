"""Cost of the L1 Ferrari-Canny epsilon: expanding polytope (ours) vs the full Qhull hull.

Run on one core:
    OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 taskset -c 1 .venv/bin/python benchmarks/bench_quality.py

Both methods get the same random grasps; the script prints ms per call, the ratio, and the largest
relative disagreement, and first the cost of the process' first call (numba compiles the loop, or
loads it from its on-disk cache: delete ``drake_prosthesis/__pycache__/grasp_quality*.nb*`` to see
the compile). Two grasp families: contacts spread over an ellipsoid (hard: the full hull
has ~16 000 facets) and hand-like grasps (contacts clustered on five digits and the palm around a
soup-can-sized cylinder). Target: <= 2 ms for 20 contacts x 8 edges.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from drake_prosthesis.metrics.epsilon import ferrari_canny_l1, ferrari_canny_l1_qhull


def ellipsoid_grasp(n: int, rng: np.random.Generator, axes=(0.04, 0.05, 0.07)):
    a = np.asarray(axes)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    p = d * a
    nrm = -p / a**2
    return p, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


def hand_like_grasp(n: int, rng: np.random.Generator, radius=0.033, height=0.10):
    """Contacts on a cylinder: thumb on one side, four fingers and the palm around the other."""
    centres = np.deg2rad([180.0, -40.0, -10.0, 20.0, 50.0, 0.0])  # thumb, 4 fingers, palm (azimuth)
    heights = np.array([0.0, 0.03, 0.01, -0.01, -0.03, 0.0])
    digit = rng.integers(0, len(centres), size=n)
    az = centres[digit] + rng.normal(scale=0.15, size=n)
    z = heights[digit] + rng.normal(scale=0.01, size=n)
    z = np.clip(z, -height / 2, height / 2)
    p = np.c_[radius * np.cos(az), radius * np.sin(az), z]
    nrm = -np.c_[np.cos(az), np.sin(az), np.zeros(n)]
    return p, nrm


def time_calls(fn, grasps, mu, repeats):
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        out = [fn(p, n, mu) for p, n in grasps]
        best = min(best, (time.perf_counter() - t) / len(grasps))
    return 1e3 * best, np.array(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contacts", type=int, default=20)
    ap.add_argument("--grasps", type=int, default=20)
    ap.add_argument("--mu", type=float, default=0.5)
    ap.add_argument("--repeats", type=int, default=3, help="best of N passes (ours); Qhull runs once")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count()
    print(f"{args.contacts} contacts x 8 edges = {8 * args.contacts} wrenches, mu={args.mu}, "
          f"{args.grasps} grasps per family; CPU cores available={cores}, OPENBLAS_NUM_THREADS={threads}")
    rng = np.random.default_rng(args.seed)
    t = time.perf_counter()
    ferrari_canny_l1(*ellipsoid_grasp(args.contacts, np.random.default_rng(args.seed + 1)), args.mu)
    print(f"first call in this process (numba compile or cache load): {time.perf_counter() - t:.2f} s")
    ok = True
    for name, make in [("ellipsoid", ellipsoid_grasp), ("hand-like", hand_like_grasp)]:
        grasps = [make(args.contacts, rng) for _ in range(args.grasps)]
        ferrari_canny_l1(*grasps[0], args.mu)  # warm-up
        ours_ms, ours = time_calls(ferrari_canny_l1, grasps, args.mu, args.repeats)
        hull_ms, hull = time_calls(ferrari_canny_l1_qhull, grasps, args.mu, 1)
        denom = np.maximum(np.abs(hull), 1e-300)
        rel = np.where(hull > 0, np.abs(ours - hull) / denom, np.abs(ours - hull))
        agree = bool(np.all(rel <= 1e-9))
        ok &= agree
        print(f"{name:10s} ours {ours_ms:7.2f} ms/call   naive Qhull {hull_ms:7.2f} ms/call   "
              f"speed-up {hull_ms / ours_ms:5.1f}x   max rel diff {rel.max():.1e} "
              f"({'agree' if agree else 'DISAGREE'} to 1e-9)   eps mean {ours.mean():.3f}, "
              f"force closure {int((ours > 0).sum())}/{len(ours)}")
    print("target: <= 2 ms per call for 20 contacts x 8 edges on one core")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
