"""``drake-prosthesis train postural|kinematic|force``: the evaluations of thesis chapters 3 and 4.

Each command trains the models and writes them, PNG figures and ``metrics.json`` into ``--out``
(see :mod:`drake_prosthesis.synergies.pipelines` and
:mod:`drake_prosthesis.synergies.force_pipeline`). Ours are labelled as trained on synthetic
data unless ``--data`` points at real recordings; the thesis' values for its human data are
printed beside them.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force_pipeline import DEFAULT_EPOCHS

_POSTURAL = ("Postural synergies (thesis 3.1): reproduction error of PCA-2, AE-2, AE-2 + size "
             "and AE-3 + size per grasp type (Fig. 3.9), cluster structure (Fig. 3.10), "
             "generation.")
_KINEMATIC = ("Kinematic synergies (thesis 3.2): explained variance (Fig. 3.18), per-joint "
              "reproduction error (Fig. 3.19), arm synergies (Fig. 3.17) by approach direction, "
              "and synergy primitives (3.3): reproduction error vs the direct synergy "
              "representation (Fig. 3.22), specificity.")
_FORCE = ("Learn the static, temporal and dynamic grasp force synergies of thesis chapter 4 from "
          "handover force data and write models, PNG figures and metrics.json (thesis values "
          "beside ours). Re-running resumes training.")


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``train`` command group (``postural``, ``kinematic``, ``force``)."""
    train = subparsers.add_parser("train", help="learn grasp synergy models from demonstrations",
                                  description="Learn grasp synergy models (thesis ch. 3, 4).")
    train_sub = train.add_subparsers(dest="train_command", metavar="MODEL")
    train_sub.required = True

    p = train_sub.add_parser("postural", help="postural synergies: PCA-2 vs synergy autoencoder "
                             "(thesis 3.1)", description=_POSTURAL)
    _common_args(p, "out/postural_synergies")
    p.add_argument("--epochs", type=int, default=200, help="autoencoder epochs (default 200)")
    p.add_argument("--folds", type=int, default=10,
                   help="cross-validation folds for Fig. 3.9 (default 10; 0 = 90/10 split only)")
    p.set_defaults(func=_postural)

    k = train_sub.add_parser("kinematic", help="kinematic and arm synergies, synergy primitives "
                             "(thesis 3.2, 3.3)", description=_KINEMATIC)
    _common_args(k, "out/kinematic_synergies")
    k.add_argument("--n-synergies", type=int, default=6, help="kinematic synergies (default 6)")
    k.add_argument("--n-basis", type=int, default=20, help="VMP kernels per synergy (default 20)")
    k.add_argument("--group-by", choices=["type", "group"], default="type",
                   help="one primitive per GRASP type (default) or per Table 3.1 group")
    k.set_defaults(func=_kinematic)

    f = train_sub.add_parser(
        "force",
        help="learn static, temporal and dynamic grasp force synergies (thesis ch. 4)",
        description=_FORCE,
    )
    f.add_argument("--data", default=None,
                   help="handover force data file/folder (default: generate the synthetic study)")
    f.add_argument("--epochs", type=int, default=DEFAULT_EPOCHS,
                   help=f"LSTM epochs per phase, pre-training and training (default "
                        f"{DEFAULT_EPOCHS}; thesis 1500)")
    f.add_argument("--out", default="out/force_synergies", help="output folder")
    f.add_argument("--seed", type=int, default=0, help="seed of data generation and training")
    f.add_argument("--n-time", type=int, default=50,
                   help="samples per demonstration on the relative-time grid")
    f.add_argument("--device", default="auto", help="'auto' (GPU when present), 'cpu' or 'cuda'")
    f.add_argument("--threads", type=int, default=1,
                   help="CPU threads for torch (default 1: the LSTMs are tiny, and extra threads "
                        "slow training down sharply on a busy machine)")
    f.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    f.set_defaults(func=_force)
    return train


def _common_args(p: argparse.ArgumentParser, out: str) -> None:
    p.add_argument("--data", default=None,
                   help="data file written by drake_prosthesis.datasets.save (default: generate "
                        "the synthetic study)")
    p.add_argument("--out", default=out, help=f"output folder (default {out})")
    p.add_argument("--seed", type=int, default=0, help="seed of data generation and training")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument("--n-subjects", type=int, default=15,
                   help="subjects of the generated study (default 15, as the thesis)")


# ----------------------------------------------------------------------------------------------
# argument checks shared by postural and kinematic
# ----------------------------------------------------------------------------------------------
_DATA_KIND = {"StaticGraspData": "static", "KinematicGraspData": "kinematic"}


def _load_or_generate(args, kind_cls: str, generator: str):
    """The data set of ``--data`` (a file, or a folder holding one file of the kind), or the
    synthetic study made by ``drake_prosthesis.datasets.<generator>``."""
    from drake_prosthesis import datasets as ds
    from drake_prosthesis.datasets.io import data_files_of_kind

    if args.data:
        path = Path(args.data)
        if path.is_dir():  # a folder of `data generate all`: the file of the kind needed
            kind = _DATA_KIND[kind_cls]
            found = data_files_of_kind(path, kind)
            if len(found) != 1:
                what = "no" if not found else f"{len(found)}"
                raise UserError(f"--data {path}: {what} '{kind}' data file(s) in this folder; give the file")
            path = found[0]
        elif not (path.exists() or path.with_suffix(".npz").exists()):
            raise UserError(f"--data {path}: no such file")
        data = ds.load(path)
        if type(data).__name__ != kind_cls:
            raise UserError(f"--data {path}: holds {type(data).__name__}, need {kind_cls}")
        return data
    if args.n_subjects < 1:
        raise UserError(f"--n-subjects must be >= 1; got {args.n_subjects}")
    print(f"generating the synthetic study ({generator}, seed {args.seed}) ...")
    return getattr(ds, generator)(seed=args.seed, n_subjects=args.n_subjects, progress=True)


def _prepare_out(args) -> Path:
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise UserError(f"--out {out}: cannot create ({err})") from None
    if args.threads < 1:
        raise UserError(f"--threads must be >= 1; got {args.threads}")
    return out


# ----------------------------------------------------------------------------------------------
# commands
# ----------------------------------------------------------------------------------------------
def _postural(args) -> int:
    import torch

    from drake_prosthesis.synergies.pipelines import run_postural_pipeline

    if args.epochs < 1 or args.folds < 0 or args.folds == 1:
        raise UserError("--epochs must be >= 1 and --folds 0 or >= 2")
    out = _prepare_out(args)
    torch.set_num_threads(args.threads)
    data = _load_or_generate(args, "StaticGraspData", "generate_static_study")
    metrics = run_postural_pipeline(data, out, epochs=args.epochs, folds=args.folds,
                                    seed=args.seed, progress=True, log=print)
    print(f"wrote {out}/metrics.json, figures and the model in {out}/model "
          f"({metrics['elapsed_s']:.0f} s)")
    return 0


def _kinematic(args) -> int:
    from drake_prosthesis.synergies.pipelines import run_kinematic_pipeline

    if args.n_synergies < 1 or args.n_basis < 2:
        raise UserError("--n-synergies must be >= 1 and --n-basis >= 2")
    out = _prepare_out(args)
    data = _load_or_generate(args, "KinematicGraspData", "generate_kinematic_study")
    run_kinematic_pipeline(data, out, n_synergies=args.n_synergies, n_basis=args.n_basis,
                           group_by=args.group_by, seed=args.seed, log=print)
    print(f"wrote {out}/metrics.json, figures and models in {out}/model")
    return 0


def _force(args) -> int:
    if args.epochs < 0:
        raise UserError(f"--epochs must be >= 0, got {args.epochs}")
    if args.n_time < 2:
        raise UserError(f"--n-time must be >= 2, got {args.n_time}")
    if args.device not in ("auto", "cpu") and not args.device.startswith("cuda"):
        raise UserError(f"--device must be auto, cpu or cuda[:N], got {args.device!r}")
    import torch

    from drake_prosthesis.synergies import force_pipeline

    torch.set_num_threads(max(1, args.threads))
    t0 = time.perf_counter()
    try:
        study = force_pipeline.load_force_study(args.data, seed=args.seed)
    except UserError as err:
        if args.data is None:
            raise
        raise UserError(f"--data {err}") from None  # the library's message starts with the path
    metrics = force_pipeline.run_force_pipeline(
        study, args.out, epochs=args.epochs, n_time=args.n_time, seed=args.seed,
        device=args.device, figures=not args.no_figures, progress=True, log=print)
    rep = metrics["reproduction"]
    print(f"static synergies for 90 %: {metrics['static']['n_synergies_90pct']}")
    print(f"static reproduction error: {rep['static_error_n']}")
    print(f"dynamic reproduction error (test): {rep['dynamic_test_error_n']}")
    if "generated" in metrics.get("epsilon", {}):
        print(f"epsilon generated / demonstrated: {metrics['epsilon']['generated']} / "
              f"{metrics['epsilon']['demonstrated']}")
    print(f"done in {time.perf_counter() - t0:.0f} s; results in {args.out}")
    return 0
