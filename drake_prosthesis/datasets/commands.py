"""``drake-prosthesis data``: generate the synthetic studies and describe data files."""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

import numpy as np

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

    if not args.file.exists() and not args.file.with_suffix(".npz").exists():
        raise UserError(f"{args.file}: no such file")
    data = ds.load(args.file)
    meta = data.metadata
    kind = meta["kind"]
    print(f"{args.file}: kind={kind} items={len(data)} synthetic={meta.get('synthetic')} "
          f"seed={meta.get('seed')}")
    print(f"provenance: {meta.get('provenance', '-')}")
    if kind == "static":
        labels = {"subject": data.subject, "grasp type": data.grasp_type,
                  "object": data.object_name}
        values, names = data.postures, meta["joint_names"]
    else:
        tr = data.trials
        labels = {"subject": [t.subject for t in tr]}
        if kind in ("kinematic", "handover"):
            labels["grasp type"] = [t.grasp_type for t in tr]
        labels["object"] = [t.object_name for t in tr]
        if kind in ("kinematic", "prosthesis_demos"):
            labels["approach"] = [t.approach for t in tr]
        if kind == "handover":
            labels["fill level"] = [t.fill_level for t in tr]
        field = {"kinematic": "joints", "handover": "forces",
                 "prosthesis_demos": "joints"}[kind]
        values = np.concatenate([getattr(t, field) for t in tr])
        names = meta.get("pad_names") if kind == "handover" else meta["joint_names"]
        durations = np.array([t.times[-1] for t in tr])
        print(f"duration: {durations.min():.2f}-{durations.max():.2f} s "
              f"(mean {durations.mean():.2f}); samples {len(values)}")
    for key, vals in labels.items():
        c = Counter(map(str, vals))
        items = ", ".join(f"{k}: {v}" for k, v in sorted(c.items()))
        print(f"{key} ({len(c)}): {items}")
    unit = "N" if kind == "handover" else "rad"
    print(f"ranges ({unit}):")
    for j, name in enumerate(names):
        print(f"  {name:14s} {values[:, j].min():8.3f} {values[:, j].max():8.3f} "
              f"mean {values[:, j].mean():8.3f}")
    if not args.no_plot:
        out = args.plot or args.file.with_name(args.file.stem + "_describe.png")
        _plot(values, names, unit, kind, out)
        print(f"plot: {out}")
    return 0


def _plot(values: np.ndarray, names: list[str], unit: str, kind: str, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(max(6, 0.45 * len(names)), 4))
    ax.boxplot(values, showfliers=False)
    ax.set_xticks(range(1, len(names) + 1), names, rotation=70, fontsize=8)
    ax.set_ylabel(unit)
    ax.set_title(f"{kind}: distribution per column (synthetic data labelled in metadata)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
