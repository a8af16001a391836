"""LSTM autoencoder (dynamic force synergies) training time per epoch.

Data of the thesis' size: 466 demonstrations x 50 relative-time samples x 18 pads (the synthetic
handover study when its generator is available, else constructed ramps). Prints seconds per
epoch for pre-training (reproduction loss, encoder run once) and training (full Eq. 4.3 loss,
encoder run three times), on the CPU with 2 threads and on a CUDA GPU when present, and what
the thesis' 1500 + 1500 epochs would take.

    .venv/bin/python benchmarks/bench_force.py [--epochs 5] [--threads 1,2] [--batch-size 32]

On a busy 2-core machine 2 torch threads are far slower than 1 for these tiny LSTMs (threads
wait for each other at every small operation), which is why ``train force`` defaults to 1.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from drake_prosthesis.synergies.force import relative_time_sequences
from drake_prosthesis.synergies.force_dynamic import (
    DynamicForceSynergies,
    DynamicForceSynergyConfig,
)


def handover_like(n: int = 466, n_time: int = 50, seed: int = 0):
    try:
        from drake_prosthesis.datasets import generate_handover_study

        data = generate_handover_study(seed=seed)
        x = relative_time_sequences([t.forces for t in data.trials],
                                    [t.times for t in data.trials], n_time)
        return x, [t.grasp_type for t in data.trials], "synthetic handover study"
    except ImportError:
        pass
    rng = np.random.default_rng(seed)
    u = np.linspace(0, 1, n_time)
    prof = u * u * (3 - 2 * u)
    types = rng.integers(0, 16, n)
    patterns = rng.uniform(0, 8, (16, 18)) * (rng.uniform(size=(16, 18)) < 0.4)
    x = prof[None, :, None] * patterns[types][:, None, :] * rng.uniform(0.7, 1.3, (n, 1, 1))
    return x, [f"type{t}" for t in types], "constructed ramps"


def time_epochs(x, labels, device: str, epochs: int, batch_size: int) -> tuple[float, float]:
    cfg = DynamicForceSynergyConfig(pretrain_epochs=epochs, train_epochs=epochs,
                                    batch_size=batch_size)
    model = DynamicForceSynergies(cfg, device=device).fit(x, labels)
    sec = np.asarray(model.history_.seconds)
    # drop the first epoch of each phase (warm-up, allocation)
    return float(np.median(sec[1:epochs])), float(np.median(sec[epochs + 1:]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--epochs", type=int, default=5, help="timed epochs per phase")
    ap.add_argument("--threads", default="1,2", help="comma-separated torch thread counts")
    ap.add_argument("--batch-size", type=int, default=32)
    args = ap.parse_args()
    x, labels, source = handover_like()
    print(f"data: {x.shape[0]} demonstrations x {x.shape[1]} samples x 18 pads ({source})")
    runs = [("cpu", int(n)) for n in args.threads.split(",")]
    if torch.cuda.is_available():
        runs.append(("cuda", 1))
    for dev, threads in runs:
        torch.set_num_threads(threads)
        t0 = time.perf_counter()
        pre, full = time_epochs(x, labels, dev, max(args.epochs, 2), args.batch_size)
        name = torch.cuda.get_device_name(0) if dev == "cuda" else f"cpu, {threads} threads"
        print(f"[{name}] batch {args.batch_size}: pre-training {pre:.3f} s/epoch, "
              f"full loss {full:.3f} s/epoch; thesis 1500+1500 epochs ~ "
              f"{1500 * (pre + full) / 60:.1f} min (bench wall {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
