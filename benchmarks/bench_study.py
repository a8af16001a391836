"""Study throughput: episodes per minute with 1 and 2 local worker processes, and the scaling.

    .venv/bin/python benchmarks/bench_study.py                 # real closed-loop episodes
    .venv/bin/python benchmarks/bench_study.py --episodes 8    # more episodes, steadier numbers
    .venv/bin/python benchmarks/bench_study.py --fake 0.5      # executor only: fake 0.5 s episodes

The same planned episodes (SAC, SAP, CSC on the soup can, side grasp, virtual subjects of the
default population) run once per worker count into fresh folders; the wall time includes the
workers' start-up (spawn, imports). Results of both runs must be equal (checked). With real
episodes the ratio is bounded by the cores: on a 2-core machine shared with other work expect
well under 2.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from drake_prosthesis.study.executors import LocalExecutor
from drake_prosthesis.study.runner import results_table, run_study
from drake_prosthesis.study.spec import load_study_spec

FAKE = "drake_prosthesis.study.fake_episode:fake_episode"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=6, help="episodes per run (default 6)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--fake", type=float, default=None, metavar="SECONDS",
                    help="use the fake episode sleeping this long instead of the simulation")
    args = ap.parse_args()

    n_subj = -(-args.episodes // 3)
    text = (f"name: bench\nsubjects: {{count: {n_subj}}}\nobjects: [tomato_soup_can]\n"
            "approaches: [side]\npractice: {enabled: false}\n")
    if args.fake is not None:
        text += f"episode_function: {FAKE}\n"
        os.environ["DRAKE_PROSTHESIS_FAKE_EPISODE_S"] = str(args.fake)
    spec = load_study_spec(data=text)
    kind = f"fake episodes ({args.fake} s each)" if args.fake is not None else "closed-loop episodes"
    print(f"{args.episodes} {kind}, {os.cpu_count()} CPUs")
    rate, tables = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for w in args.workers:
            t0 = time.perf_counter()
            run = run_study(spec, Path(tmp) / f"w{w}", executor=LocalExecutor(workers=w),
                            progress=False, limit=args.episodes)
            wall = time.perf_counter() - t0
            rate[w] = 60.0 * run.ran / wall
            tables[w] = results_table(Path(tmp) / f"w{w}")
            print(f"workers {w}: {run.ran} episodes ({run.errors} errors) in {wall:.1f} s -> "
                  f"{rate[w]:.2f} episodes/min")
    ws = sorted(rate)
    if len(ws) > 1:
        print(f"scaling {ws[-1]} vs {ws[0]} workers: {rate[ws[-1]] / rate[ws[0]]:.2f}x")
    same = all(tables[w] == tables[ws[0]] for w in ws)
    print(f"same results for every worker count: {same}")


if __name__ == "__main__":
    main()
