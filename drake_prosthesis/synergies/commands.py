"""``drake-prosthesis train postural|kinematic``: the evaluations of thesis chapter 3.

Each command trains the models, writes them, PNG figures and ``metrics.json`` (rewritten after
every stage, so an interrupted run keeps what it finished) into ``--out``. Ours are labelled as
trained on synthetic data unless ``--data`` points at real recordings; the thesis' values for
its human data are printed beside them. ``train force`` is attached from
:mod:`drake_prosthesis.synergies.force_commands` when that module is present.
"""

from __future__ import annotations

import argparse
import importlib
import json
import time
from pathlib import Path

import numpy as np

from drake_prosthesis.errors import UserError

#: Thesis numbers for the human study (3.1.4, 5.2), printed beside ours.
THESIS_POSTURAL = {
    "size_input_error_reduction_pct": 26.0,   # AE-2 + size vs AE-2 (Fig. 3.9)
    "cluster_distance_pinch_cylindrical": 0.50,
    "cluster_distance_spherical_disk": 0.25,
    "prosthesis_success_overall_pct": 84.9,
    "prosthesis_success_power_pct": 94.0,
}

#: Novel objects of thesis 5.2 per prosthesis grasp type, by their names in the object database
#: (thesis: coke bottle, fizzy tablets, canned meat / pear, strawberry, plum / chips, water glass,
#: powdered sugar / bandaid package, rusk, green soup).
NOVEL_OBJECTS_5_2 = {
    "cylindrical": ["cola bottle", "fizzy tablets", "potted meat can"],
    "spherical": ["pear", "strawberry", "plum"],
    "disk": ["chips can", "water glass", "powdered sugar box"],
    "pinch": ["band-aid package", "rusk box", "green soup packet"],
}


# ----------------------------------------------------------------------------------------------
# registration
# ----------------------------------------------------------------------------------------------
def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``train`` command group (``postural``, ``kinematic`` and, if present, ``force``)."""
    train = subparsers.add_parser("train", help="learn grasp synergy models from demonstrations",
                                  description="Learn grasp synergy models (thesis ch. 3, 4).")
    train_sub = train.add_subparsers(dest="train_command", metavar="MODEL")
    train_sub.required = True

    p = train_sub.add_parser("postural", help="postural synergies: PCA-2 vs synergy autoencoder "
                             "(thesis 3.1)", description=_cmd_postural.__doc__)
    _common_args(p, "out/postural_synergies")
    p.add_argument("--epochs", type=int, default=200, help="autoencoder epochs (default 200)")
    p.add_argument("--folds", type=int, default=10,
                   help="cross-validation folds for Fig. 3.9 (default 10; 0 = 90/10 split only)")
    p.set_defaults(func=_cmd_postural)

    k = train_sub.add_parser("kinematic", help="kinematic and arm synergies, synergy primitives "
                             "(thesis 3.2, 3.3)", description=_cmd_kinematic.__doc__)
    _common_args(k, "out/kinematic_synergies")
    k.add_argument("--n-synergies", type=int, default=6, help="kinematic synergies (default 6)")
    k.add_argument("--n-basis", type=int, default=20, help="VMP kernels per synergy (default 20)")
    k.add_argument("--group-by", choices=["type", "group"], default="type",
                   help="one primitive per GRASP type (default) or per Table 3.1 group")
    k.set_defaults(func=_cmd_kinematic)

    try:
        force = importlib.import_module("drake_prosthesis.synergies.force_commands")
    except ModuleNotFoundError as err:
        if err.name != "drake_prosthesis.synergies.force_commands":
            raise
    else:
        if hasattr(force, "register_train"):
            force.register_train(train_sub)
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
# helpers
# ----------------------------------------------------------------------------------------------
def _datasets():
    try:
        return importlib.import_module("drake_prosthesis.datasets")
    except ImportError as err:
        raise UserError(f"drake_prosthesis.datasets is not available: {err}") from err


def _load_or_generate(args, kind_cls: str, generator: str, **gen_kwargs):
    ds = _datasets()
    if args.data:
        path = Path(args.data)
        if path.is_dir():  # a folder of `data generate all`: the file of the kind needed
            import json

            kind = {"StaticGraspData": "static", "KinematicGraspData": "kinematic"}.get(kind_cls)
            found = []
            for side in sorted(path.glob("*.json")):
                try:
                    meta = json.loads(side.read_text())
                except (OSError, ValueError):
                    continue
                if isinstance(meta, dict) and meta.get("kind") == kind and side.with_suffix(".npz").exists():
                    found.append(side.with_suffix(".npz"))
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
    if not hasattr(ds, generator):
        raise UserError(f"this build has no synthetic data generator {generator}(); pass --data")
    if args.n_subjects < 1:
        raise UserError(f"--n-subjects must be >= 1; got {args.n_subjects}")
    print(f"generating the synthetic study ({generator}, seed {args.seed}) ...")
    return getattr(ds, generator)(seed=args.seed, n_subjects=args.n_subjects, progress=True,
                                  **gen_kwargs)


class _Metrics:
    """metrics.json, rewritten after every stage."""

    def __init__(self, path: Path, header: dict):
        self.path = path
        self.data = dict(header)
        self.write()

    def __setitem__(self, key, value):
        self.data[key] = value
        self.write()

    def write(self):
        tmp = self.path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(self.data, indent=2, default=_json_default) + "\n")
        tmp.replace(self.path)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o))


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _synthetic_label(data) -> str:
    return "synthetic data" if data.metadata.get("synthetic", False) else "recorded data"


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
# train postural
# ----------------------------------------------------------------------------------------------
def _cmd_postural(args) -> int:
    """Postural synergies (thesis 3.1): reproduction error of PCA-2, AE-2, AE-2 + size and
    AE-3 + size per grasp type (Fig. 3.9), cluster structure (Fig. 3.10), generation."""
    import torch

    from drake_prosthesis.synergies import postural as P

    if args.epochs < 1 or args.folds < 0 or args.folds == 1:
        raise UserError("--epochs must be >= 1 and --folds 0 or >= 2")
    out = _prepare_out(args)
    torch.set_num_threads(args.threads)
    data = _load_or_generate(args, "StaticGraspData", "generate_static_study")
    X, types = data.postures, np.asarray(data.grasp_type).astype(str)
    eta = data.normalized_diameter()
    source = _synthetic_label(data)
    metrics = _Metrics(out / "metrics.json", {
        "trained_on": source, "n_postures": len(X), "data_hash": P.data_hash(X, types, eta),
        "seed": args.seed, "thesis": THESIS_POSTURAL,
        "note": "ours are from the synthetic static study, not the thesis' human recordings"
        if source == "synthetic data" else "ours are from the recordings given with --data"})
    variants = {
        "PCA-2": lambda: P.PosturalPCA(2),
        "AE-2": lambda: P.SynergyAutoencoder(2, use_size=False, n_epochs=args.epochs,
                                             random_state=args.seed),
        "AE-2 + size": lambda: P.SynergyAutoencoder(2, use_size=True, n_epochs=args.epochs,
                                                    random_state=args.seed),
        "AE-3 + size": lambda: P.SynergyAutoencoder(3, use_size=True, n_epochs=args.epochs,
                                                    random_state=args.seed),
    }

    # Fig. 3.9: reproduction error per grasp type.
    t0 = time.perf_counter()
    tr, te = P.train_test_split_postures(len(X), types, 0.1, args.seed)
    repro = {}
    for name, make in variants.items():
        sizes = eta if "size" in name else None
        if args.folds:
            print(f"[{name}] {args.folds}-fold cross-validation ...")
            cv = P.cross_validate(make, X, types, sizes, args.folds, args.seed, progress=True)
            cv.pop("folds")
            repro[name] = cv
        else:
            model = make().fit(X[tr], types[tr], None if sizes is None else sizes[tr])
            err = P.reproduction_error_deg(
                X[te], model.reconstruct(X[te], None if sizes is None else sizes[te]))
            repro[name] = {"overall_deg": float(err.mean()), "per_type_deg": {
                c: float(err[types[te] == c].mean()) for c in np.unique(types)}}
        print(f"[{name}] held-out reproduction error {repro[name]['overall_deg']:.2f} deg")
        metrics["reproduction_error_deg"] = repro
    reduction = 100 * (1 - repro["AE-2 + size"]["overall_deg"] / repro["AE-2"]["overall_deg"])
    metrics["size_input_error_reduction_pct"] = {"ours": reduction, "thesis": 26.0}
    print(f"size input reduces the AE-2 error by {reduction:.0f} % (thesis: 26 %)")
    _plot_reproduction(out / "reproduction_error.png", repro, source)

    # Final model: AE-3 + size on the 90 % split, tested on the held-out 10 %.
    print("[AE-3 + size] final model on the 90/10 split ...")
    model = P.SynergyAutoencoder(3, use_size=True, n_epochs=args.epochs,
                                 random_state=args.seed, verbose=True)
    model.fit(X[tr], types[tr], eta[tr])
    test_err = P.reproduction_error_deg(X[te], model.reconstruct(X[te], eta[te]))
    model.save(out / "model", extra_metadata={
        "trained_on": source, "dataset_metadata": {k: v for k, v in data.metadata.items()
                                                   if isinstance(v, (str, int, float, bool))},
        "test_error_deg": float(test_err.mean()), "split": "stratified 90/10",
        "joint_names": list(data.metadata.get("joint_names", []))})
    classes, D = model.cluster_distances()
    idx = {c: i for i, c in enumerate(classes)}
    structure = {"classes": list(classes), "mean_distance_fraction": D,
                 "synergy_space_size": model.synergy_space_size_,
                 "cluster_means": model.cluster_means_, "cluster_stds": model.cluster_stds_}
    for a, b, key in (("pinch", "cylindrical", "pinch_cylindrical"),
                      ("spherical", "disk", "spherical_disk")):
        if a in idx and b in idx:
            structure[key] = {"ours": float(D[idx[a], idx[b]]),
                              "thesis": THESIS_POSTURAL[f"cluster_distance_{key}"]}
            print(f"cluster distance {a}-{b}: {D[idx[a], idx[b]]:.2f} of the synergy space "
                  f"(thesis {THESIS_POSTURAL[f'cluster_distance_{key}']:.2f})")
    metrics["final_model"] = {"test_error_deg": float(test_err.mean()), "path": "model"}
    metrics["cluster_structure"] = structure
    S = model.transform(X)
    _plot_clusters(out, S, types, model, source, args.seed)

    # Generation within one standard deviation of each type's cluster mean (thesis 3.1.3/5.2).
    metrics["generated_grasps"] = _generate_grasps(model, out, source, args.seed)
    metrics["elapsed_s"] = time.perf_counter() - t0
    print(f"wrote {out}/metrics.json, figures and the model in {out}/model "
          f"({time.perf_counter() - t0:.0f} s)")
    return 0


def _plot_reproduction(path: Path, repro: dict, source: str) -> None:
    plt = _plt()
    types = list(next(iter(repro.values()))["per_type_deg"])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    w = 0.8 / len(repro)
    for k, (name, r) in enumerate(repro.items()):
        vals = [r["per_type_deg"][t] for t in types]
        errs = [r.get("per_type_std_deg", {}).get(t, 0.0) for t in types]
        ax.bar(np.arange(len(types)) + k * w, vals, w, yerr=errs, label=name, capsize=2)
    ax.set_xticks(np.arange(len(types)) + 0.4 - w / 2, types)
    ax.set_ylabel("mean abs. joint error [deg]")
    ax.set_title(f"Reproduction error (cf. thesis Fig. 3.9) - {source}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _plot_clusters(out: Path, S, types, model, source: str, seed: int) -> None:
    from sklearn.manifold import TSNE

    plt = _plt()
    emb = TSNE(n_components=2, random_state=seed, init="pca",
               perplexity=min(30.0, max(2.0, len(S) / 10))).fit_transform(S)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for c in model.classes_:
        m = types == c
        axes[0].scatter(emb[m, 0], emb[m, 1], s=4, label=c)
    axes[0].set_title("t-SNE of the synergy space (cf. Fig. 3.10a)")
    axes[0].legend(fontsize=8, markerscale=3)
    k = model.cluster_means_.shape[1]
    w = 0.8 / len(model.classes_)
    for i, c in enumerate(model.classes_):
        axes[1].bar(np.arange(k) + i * w, model.cluster_means_[i], w,
                    yerr=model.cluster_stds_[i], label=c, capsize=2)
    axes[1].set_xticks(np.arange(k) + 0.4 - w / 2, [f"synergy {j + 1}" for j in range(k)])
    axes[1].set_title("cluster means +/- std (cf. Fig. 3.10b)")
    fig.suptitle(source)
    fig.tight_layout()
    fig.savefig(out / "synergy_clusters.png", dpi=120)
    plt.close(fig)


def _generate_grasps(model, out: Path, source: str, seed: int) -> dict:
    """Grasps for the prosthesis' four types on the static-study objects and the novel objects
    of thesis 5.2, with their thumb / finger motor targets."""
    from drake_prosthesis.synergies.prosthesis_mapping import (
        PROSTHESIS_GRASP_TYPES, PostureToMotorMapping)

    ds = _datasets()
    mapping = PostureToMotorMapping()
    rng = np.random.default_rng(seed)
    static_objects = getattr(ds, "STATIC_OBJECTS", {})
    rows, missing = [], []
    for gt in PROSTHESIS_GRASP_TYPES:
        if gt not in model.classes_:
            continue
        for kind, names in (("training", static_objects.get(gt, [])),
                            ("novel", NOVEL_OBJECTS_5_2[gt])):
            for name in names:
                try:
                    d = float(ds.get_object(name).diameter_m)
                except Exception:  # object not in the database: report, do not guess a size
                    missing.append(name)
                    continue
                q = model.generate(gt, d, rng=rng)[0]
                thumb, fingers = mapping.motor_targets(q[None])[0]
                rows.append({"grasp_type": gt, "object": name, "objects_set": kind,
                             "also_in_training": kind == "novel" and name in static_objects.get(
                                 gt, []),
                             "diameter_m": d, "posture_rad": q.tolist(),
                             "thumb_motor": float(thumb), "finger_motor": float(fingers)})
    (out / "generated_grasps.json").write_text(json.dumps(
        {"trained_on": source, "grasps": rows, "objects_without_size": missing}, indent=1) + "\n")
    if rows:
        plt = _plt()
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for gt in PROSTHESIS_GRASP_TYPES:
            r = [x for x in rows if x["grasp_type"] == gt]
            if r:
                ax.scatter([x["diameter_m"] * 1e3 for x in r], [x["finger_motor"] for x in r],
                           label=gt, marker="o")
        ax.set_xlabel("object diameter [mm]")
        ax.set_ylabel("finger motor target [rel. closure]")
        ax.set_title(f"Generated grasps -> prosthesis targets ({source})")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "generated_grasps.png", dpi=120)
        plt.close(fig)
    return {"n_generated": len(rows), "objects_without_size": missing,
            "file": "generated_grasps.json",
            "executed_on_prosthesis": False,
            "note": "execution with the 4-point protocol needs the simulation station"}


# ----------------------------------------------------------------------------------------------
# train kinematic
# ----------------------------------------------------------------------------------------------
def _cmd_kinematic(args) -> int:
    """Kinematic synergies (thesis 3.2): explained variance (Fig. 3.18), per-joint reproduction
    error (Fig. 3.19), arm synergies (Fig. 3.17) by approach direction, and synergy primitives
    (3.3): reproduction error vs the direct synergy representation (Fig. 3.22), specificity."""
    from drake_prosthesis.synergies.kinematic import (
        THESIS_ARM, THESIS_KINEMATIC, ArmSynergies, KinematicSynergies)
    from drake_prosthesis.synergies.vmp import SynergyPrimitiveLibrary, primitives_summary

    if args.n_synergies < 1 or args.n_basis < 2:
        raise UserError("--n-synergies must be >= 1 and --n-basis >= 2")
    out = _prepare_out(args)
    data = _load_or_generate(args, "KinematicGraspData", "generate_kinematic_study")
    trials = list(data.trials)
    if len(trials) < 2:
        raise UserError("the kinematic data holds fewer than 2 trials")
    source = _synthetic_label(data)
    t0 = time.perf_counter()
    joints = [np.asarray(tr.joints) for tr in trials]
    poses = [np.asarray(tr.hand_pose) for tr in trials]
    labels = np.array([tr.grasp_type if args.group_by == "type" else tr.grasp_group
                       for tr in trials]).astype(str)
    metrics = _Metrics(out / "metrics.json", {
        "trained_on": source, "n_trials": len(trials), "seed": args.seed,
        "thesis": {"kinematic": THESIS_KINEMATIC, "arm": THESIS_ARM}})

    ks = KinematicSynergies(args.n_synergies).fit(joints)
    joint_err = ks.reproduction_error_pct(joints)
    names = _joint_names(data, joints[0].shape[1])
    metrics["kinematic_synergies"] = {
        "explained_variance_ratio": ks.full_explained_variance_ratio_,
        "n_for_80pct": {"ours": ks.n_synergies_for(0.8), "thesis": 6},
        "n_for_90pct": {"ours": ks.n_synergies_for(0.9), "thesis": 8},
        "reproduction_error_pct_per_joint": dict(zip(names, joint_err)),
        "reproduction_error_pct": {"ours": float(joint_err.mean()), "thesis": 1.9}}
    print(f"kinematic synergies: {ks.n_synergies_for(0.8)} for 80 %, {ks.n_synergies_for(0.9)} "
          f"for 90 % (thesis 6 / 8); error {joint_err.mean():.2f} % of range with "
          f"{args.n_synergies} (thesis 1.9 %)")

    arm = ArmSynergies(3).fit(poses)
    arm_err = arm.reproduction_error_position_orientation_pct(poses)
    approach = [tr.approach for tr in trials]
    metrics["arm_synergies"] = {
        "explained_variance_ratio": arm.full_explained_variance_ratio_,
        "variance_2": {"ours": float(arm.full_explained_variance_ratio_[:2].sum()),
                       "thesis": 0.816},
        "n_for_80pct": {"ours": arm.n_synergies_for(0.8), "thesis": 2},
        "n_for_90pct": {"ours": arm.n_synergies_for(0.9), "thesis": 4},
        "reproduction_error_pct": {"ours": arm_err, "thesis": 2.6},
        "approach_structure": arm.approach_structure(poses, approach)}
    print(f"arm synergies: 2 explain {arm.full_explained_variance_ratio_[:2].sum():.1%} "
          f"(thesis 81.6 %); error {arm_err['overall']:.2f} % (thesis 2.6 %)")

    # Synergy primitives: one VMP per grasp type over the kinematic synergy trajectories.
    S = ks.transform_trajectories(joints)
    times = [np.asarray(tr.times) for tr in trials]
    lib = SynergyPrimitiveLibrary(n_basis=args.n_basis).fit(times, S, labels)
    prim_err = np.zeros(joints[0].shape[1])
    syn_err = np.zeros_like(prim_err)
    scale = ks.scale_
    for t, s, q, label in zip(times, S, joints, labels):
        rec_p = ks.inverse_transform(lib[label].reproduce(t, s))
        rec_s = ks.inverse_transform(s)
        prim_err += 100 * np.mean(np.abs(rec_p - q), axis=0) / scale
        syn_err += 100 * np.mean(np.abs(rec_s - q), axis=0) / scale
    prim_err /= len(trials)
    syn_err /= len(trials)
    spec = lib.specificity(times, S, labels)
    metrics["synergy_primitives"] = {
        "library": primitives_summary(lib),
        "reproduction_error_pct": {"primitive": {"ours": float(prim_err.mean()), "thesis": 3.08},
                                   "synergy": {"ours": float(syn_err.mean()), "thesis": 1.86}},
        "per_joint_pct": {"primitive": dict(zip(names, prim_err)),
                          "synergy": dict(zip(names, syn_err))},
        "specificity": {"all_types_specific": spec["all_types_specific"],
                        "own_best_per_type": spec["own_best_per_type"],
                        "demo_accuracy": spec["demo_accuracy"],
                        "thesis": "own primitive best for every type"}}
    print(f"synergy primitives: error {prim_err.mean():.2f} % vs synergies {syn_err.mean():.2f} % "
          f"(thesis 3.08 / 1.86 %); own type best for "
          f"{sum(spec['own_best_per_type'].values())}/{len(spec['own_best_per_type'])} types, "
          f"{spec['demo_accuracy']:.0%} of demonstrations")
    _save_kinematic(out / "model", ks, arm, lib, source)
    _plot_kinematic(out, ks, arm, joint_err, prim_err, syn_err, names, S, labels,
                    arm.transform_trajectories(poses), approach, source)
    metrics["elapsed_s"] = time.perf_counter() - t0
    print(f"wrote {out}/metrics.json, figures and models in {out}/model")
    return 0


def _joint_names(data, n: int) -> list[str]:
    names = data.metadata.get("joint_names")
    if not names or len(names) != n:
        try:
            names = list(_datasets().HUMAN_JOINTS_22)
        except (UserError, AttributeError):
            names = []
    return names if len(names) == n else [f"j{i}" for i in range(n)]


def _save_kinematic(path: Path, ks, arm, lib, source: str) -> None:
    import drake_prosthesis

    path.mkdir(parents=True, exist_ok=True)
    arrays = {"kinematic.components": ks.components_, "kinematic.mean": ks.pca_.mean_,
              "kinematic.data_min": ks.data_min_, "kinematic.scale": ks.scale_,
              "arm.components": arm.components_, "arm.mean": arm.pca_.mean_,
              "arm.data_min": arm.data_min_, "arm.scale": arm.scale_,
              "arm.q_reference": arm.q_reference_}
    for c, p in lib.primitives_.items():
        arrays[f"vmp.{c}.weight_mean"] = p.weight_mean_
        arrays[f"vmp.{c}.weight_cov"] = p.weight_cov_
        arrays[f"vmp.{c}.start_mean"] = p.start_mean_
        arrays[f"vmp.{c}.goal_mean"] = p.goal_mean_
    np.savez(path / "kinematic_model.npz", **arrays)
    (path / "metadata.json").write_text(json.dumps({
        "format": "drake_prosthesis.synergies.kinematic_model", "format_version": 1,
        "package_version": drake_prosthesis.__version__, "trained_on": source,
        "n_synergies": ks.n_synergies, "n_basis": lib.n_basis,
        "primitives": {c: {"duration_s": p.duration_, "n_demonstrations": p.n_demonstrations_}
                       for c, p in lib.primitives_.items()}}, indent=2) + "\n")


def _plot_kinematic(out, ks, arm, joint_err, prim_err, syn_err, names, S, labels, arm_S,
                    approach, source):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for ax, model, title in ((axes[0], ks, "kinematic synergies (cf. Fig. 3.18)"),
                             (axes[1], arm, "arm synergies (cf. Fig. 3.17a)")):
        cum = np.cumsum(model.full_explained_variance_ratio_)
        ax.plot(np.arange(1, len(cum) + 1), 100 * cum, "o-")
        for lvl in (80, 90):
            ax.axhline(lvl, color="grey", lw=0.5)
        ax.set_xlabel("synergies")
        ax.set_ylabel("explained variance [%]")
        ax.set_title(title, fontsize=9)
    fig.suptitle(source)
    fig.tight_layout()
    fig.savefig(out / "explained_variance.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(10, 3.5))
    x = np.arange(len(names))
    ax.bar(x - 0.2, syn_err, 0.4, label="kinematic synergies")
    ax.bar(x + 0.2, prim_err, 0.4, label="synergy primitives")
    ax.set_xticks(x, names, rotation=90, fontsize=7)
    ax.set_ylabel("error [% of joint range]")
    ax.set_title(f"Reproduction error per joint (cf. Fig. 3.19, 3.22) - {source}", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "reproduction_error_per_joint.png", dpi=120)
    plt.close(fig)

    fig = plt.figure(figsize=(10, 4))
    ax1 = fig.add_subplot(1, 2, 1, projection="3d")
    colors = {c: f"C{i % 10}" for i, c in enumerate(sorted(set(labels)))}
    for s, lab in zip(S, labels):
        ax1.plot(s[:, 0], s[:, 1], s[:, 2] if s.shape[1] > 2 else 0 * s[:, 0],
                 color=colors[lab], lw=0.5)
    ax1.set_title("kinematic synergy trajectories (cf. Fig. 3.13)", fontsize=9)
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    acol = {"top": "C0", "side": "C1"}
    for s, a in zip(arm_S, approach):
        ax2.plot(s[:, 0], s[:, 1], s[:, 2], color=acol.get(a, "C2"), lw=0.5)
    ax2.set_title("arm synergy trajectories: top (blue) / side (orange) (cf. Fig. 3.12)",
                  fontsize=9)
    fig.suptitle(source)
    fig.tight_layout()
    fig.savefig(out / "synergy_trajectories.png", dpi=120)
    plt.close(fig)
