"""``drake-prosthesis data``: generate the synthetic studies and describe data files."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from drake_prosthesis.errors import UserError

_STUDIES = ["static", "kinematic", "handover", "prosthesis-demos"]


def register(subparsers) -> None:
    p = subparsers.add_parser("data", help="human demonstration data (synthetic studies, files)")
    sub = p.add_subparsers(dest="data_command", metavar="ACTION")
    sub.required = True
    g = sub.add_parser("generate", help="generate synthetic studies (labelled synthetic)")
    g.add_argument("study", choices=_STUDIES + ["all"])
    g.add_argument("--out", required=True, type=Path, help="output directory")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--no-progress", action="store_true")
    g.set_defaults(func=_generate)
    d = sub.add_parser("describe", help="counts, ranges and a plot of a data file")
    d.add_argument("file", type=Path)
    d.add_argument("--plot", type=Path, default=None,
                   help="PNG to write (default: FILE stem + '_describe.png')")
    d.add_argument("--no-plot", action="store_true")
    d.set_defaults(func=_describe)


def _generate(args: argparse.Namespace) -> int:
    from drake_prosthesis import datasets as ds

    gens = {"static": ds.generate_static_study, "kinematic": ds.generate_kinematic_study,
            "handover": ds.generate_handover_study,
            "prosthesis-demos": ds.generate_prosthesis_demos}
    todo = _STUDIES if args.study == "all" else [args.study]
    args.out.mkdir(parents=True, exist_ok=True)
    for name in todo:
        t0 = time.perf_counter()
        data = gens[name](seed=args.seed, progress=not args.no_progress)
        path = ds.save(data, args.out / name.replace("-", "_"))
        print(f"{name}: {len(data)} items (synthetic) -> {path} "
              f"[{time.perf_counter() - t0:.1f} s]")
    return 0


def _describe(args: argparse.Namespace) -> int:
    from drake_prosthesis import datasets as ds
    from drake_prosthesis.datasets.summary import plot_summary, summarize

    if not args.file.exists() and not args.file.with_suffix(".npz").exists():
        raise UserError(f"{args.file}: no such file")
    s = summarize(ds.load(args.file))
    meta = s.metadata
    print(f"{args.file}: kind={s.kind} items={s.n_items} synthetic={meta.get('synthetic')} "
          f"seed={meta.get('seed')}")
    print(f"provenance: {meta.get('provenance', '-')}")
    if s.durations_s is not None:
        d = s.durations_s
        print(f"duration: {d.min():.2f}-{d.max():.2f} s "
              f"(mean {d.mean():.2f}); samples {len(s.values)}")
    for key, counts in s.label_counts.items():
        items = ", ".join(f"{k}: {v}" for k, v in counts.items())
        print(f"{key} ({len(counts)}): {items}")
    print(f"ranges ({s.unit}):")
    for name, lo, hi, mean in s.column_ranges():
        print(f"  {name:14s} {lo:8.3f} {hi:8.3f} mean {mean:8.3f}")
    if not args.no_plot:
        out = args.plot or args.file.with_name(args.file.stem + "_describe.png")
        plot_summary(s, out)
        print(f"plot: {out}")
    return 0
