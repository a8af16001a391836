"""Training time of the postural synergy autoencoder and of the VMP synergy primitive library.

Run: ``.venv/bin/python benchmarks/bench_synergies.py [--threads 2] [--epochs 200]``.
Prints measured seconds; data is the synthetic static (2250 postures) and kinematic studies.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import torch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--epochs", type=int, default=200)
    ap.add_argument("--kinematic-subjects", type=int, default=15)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)

    from drake_prosthesis.datasets import generate_kinematic_study, generate_static_study
    from drake_prosthesis.synergies.kinematic import KinematicSynergies
    from drake_prosthesis.synergies.postural import PosturalPCA, SynergyAutoencoder
    from drake_prosthesis.synergies.vmp import SynergyPrimitiveLibrary

    print(f"cores available: {os.cpu_count()}, torch threads: {args.threads}")
    t = time.perf_counter()
    static = generate_static_study(seed=0)
    print(f"static study generation: {time.perf_counter() - t:.1f} s ({len(static)} postures)")
    X, types = static.postures, static.grasp_type
    eta = static.normalized_diameter()

    import sklearn.decomposition  # noqa: F401  (import time is not fit time)

    t = time.perf_counter()
    PosturalPCA(2).fit(X, types)
    print(f"PCA-2 fit: {1e3 * (time.perf_counter() - t):.1f} ms")
    for k, use_size in ((2, False), (3, True)):
        t = time.perf_counter()
        SynergyAutoencoder(k, use_size=use_size, n_epochs=args.epochs).fit(
            X, types, eta if use_size else None)
        dt = time.perf_counter() - t
        print(f"synergy autoencoder {k} synergies{' + size' if use_size else ''}, "
              f"{len(X)} postures, {args.epochs} epochs: {dt:.1f} s "
              f"({1e3 * dt / args.epochs:.0f} ms/epoch)")

    t = time.perf_counter()
    kin = generate_kinematic_study(seed=0, n_subjects=args.kinematic_subjects)
    print(f"kinematic study generation: {time.perf_counter() - t:.1f} s "
          f"({len(kin.trials)} trials)")
    joints = [tr.joints for tr in kin.trials]
    times = [tr.times for tr in kin.trials]
    t = time.perf_counter()
    ks = KinematicSynergies(6).fit(joints)
    S = ks.transform_trajectories(joints)
    print(f"kinematic PCA over {sum(len(j) for j in joints)} postures: "
          f"{time.perf_counter() - t:.2f} s")
    t = time.perf_counter()
    lib = SynergyPrimitiveLibrary(n_basis=20).fit(times, S, [tr.grasp_type for tr in kin.trials])
    print(f"VMP library ({len(lib.primitives_)} primitives, {len(S)} demonstrations): "
          f"{time.perf_counter() - t:.2f} s")
    p = next(iter(lib.primitives_.values()))
    n = 1000
    t = time.perf_counter()
    for _ in range(n):
        p.generate(n_steps=101, via_points=[(0.5 * p.duration_, p.goal_mean_)])
    print(f"VMP generate (101 steps, 1 via-point): {1e6 * (time.perf_counter() - t) / n:.0f} us")
    print("(all data synthetic)")


if __name__ == "__main__":
    main()
