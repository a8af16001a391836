"""The whole of thesis chapter 4 on handover force data, as one pipeline.

Stages (each writes its results before the next starts, so an interrupted run keeps them):

1. analysis - contact patterns (Table 4.2), Pearson correlations (Fig. 4.4), static PCA
   (Fig. 4.5), mean synergies per type (Fig. 4.7), grasp-type discriminability (4.2.2);
2. temporal - PCA on all time samples + per-type GMR (Fig. 4.10);
3. dynamic - LSTM autoencoder, checkpointed; re-running the same command resumes it;
4. evaluation - reproduction error (Fig. 4.18), generated patterns (Fig. 4.16), epsilon of
   final force patterns at the hand model's pads (Fig. 4.19).

``metrics.json`` puts the thesis' values beside ours; ours come from synthetic data unless the
data is recorded (:func:`load_force_study`).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force import (
    THESIS_VALUES,
    StaticForceSynergies,
    contact_pattern_table,
    discriminability_index,
    pad_names,
    pearson_correlation,
    relative_time_sequences,
    stable_grasp_forces,
)

DEFAULT_EPOCHS = 150
"""LSTM epochs per phase (thesis: 1500 pre-training + 1500 training); ~2 min on 2 cores."""


@dataclass
class ForceStudy:
    """Plain-array view of handover force data for the pipeline.

    Attributes
    ----------
    forces : list of (T_i, 18) N, first contact -> stable grasp.
    times : list of (T_i,) s.
    grasp_types : (n,) labels.
    synthetic : whether the data is synthetic.
    frames : optional ``frames(i) -> (pad_positions (18,3) m, pad_normals (18,3), center (3,)
        or None, mu)`` giving trial i's hand pose for the epsilon check.
    description : provenance for the report.
    """

    forces: list
    times: list
    grasp_types: list
    synthetic: bool = True
    frames: Callable[[int], tuple] | None = None
    description: dict = field(default_factory=dict)


# ----------------------------------------------------------------------------------------------
# data


def study_from_handover(data, synthetic: bool | None = None) -> ForceStudy:
    """Wrap a ``drake_prosthesis.datasets.HandoverForceData`` for the pipeline."""
    trials = list(getattr(data, "trials", []))
    if not trials:
        raise UserError("the handover force data holds no trials")
    meta = dict(getattr(data, "metadata", {}) or {})
    if synthetic is None:
        synthetic = bool(meta.get("synthetic", True))
    return ForceStudy(
        forces=[np.asarray(t.forces, dtype=float) for t in trials],
        times=[np.asarray(t.times, dtype=float) for t in trials],
        grasp_types=[str(t.grasp_type) for t in trials],
        synthetic=synthetic,
        frames=_handover_frames(trials),
        description={k: meta[k] for k in ("synthetic", "seed", "provenance") if k in meta},
    )


def _handover_frames(trials) -> Callable[[int], tuple | None]:
    """Contact frames of each trial on the simulated human hand (thesis 4.3.4's evaluation).

    The hand posture and the object's pose come from the trial when it carries them (``posture``
    (22,), ``object_R`` (3, 3), ``object_position_m`` (3,), hand frame); otherwise the grasp is
    synthesised from its type and object with the datasets' hand model. The fingers then close
    gradually until they touch the object (``plant.human_closing.close_until_contact``);
    the pads' nearest surface points and the surface normals there are the contacts, and the
    pads off the object carry no force.
    """
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_prosthesis.datasets.study_objects import get_object
    from drake_prosthesis.plant.human_closing import close_until_contact

    cache: dict[int, tuple] = {}

    def frames(i: int):
        if i in cache:
            return cache[i]
        tr = trials[i]
        hand_len = float(getattr(tr, "hand_length_m", 0.19) or 0.19)
        posture = getattr(tr, "posture", None)
        R, p = getattr(tr, "object_R", None), getattr(tr, "object_position_m", None)
        try:
            obj = get_object(_object_model_name(tr.object_name))
        except (KeyError, ValueError, UserError):  # no model of this object: leave it out
            cache[i] = None
            return None
        mu = getattr(tr, "friction", None) or obj.friction
        if posture is None or R is None or p is None:
            from drake_prosthesis.datasets.grasp_synthesis import HANDOVER_TYPES, synthesize_grasp
            from drake_prosthesis.plant import human_hand as hand_model

            if tr.grasp_type not in HANDOVER_TYPES:
                cache[i] = None
                return None
            res = synthesize_grasp(HANDOVER_TYPES[tr.grasp_type], obj, hand_model.HumanHand(hand_len))
            posture, R, p = res.posture, res.object_R, res.object_p
        c = close_until_contact(obj, RigidTransform(RotationMatrix(np.asarray(R)), np.asarray(p)),
                                np.asarray(posture), hand_len)
        cache[i] = (c.pad_points, c.pad_normals, c.object_center, float(mu), c.pad_on_object)
        return cache[i]

    return frames


def _object_model_name(label: str) -> str:
    """The object-model name behind a handover object label (e.g. 'pitcher' -> its handle)."""
    from drake_prosthesis.datasets.handover_study import HANDOVER_OBJECT_LABEL

    inverse = {v: k for k, v in HANDOVER_OBJECT_LABEL.items()}
    return inverse.get(label, label)


def load_force_study(path: str | Path | None = None, seed: int = 0) -> ForceStudy:
    """Handover force data for the pipeline.

    Parameters
    ----------
    path : a file written by ``drake_prosthesis.datasets.save`` (either of its two paths), or a
        folder holding one (files whose name contains "handover" are tried first); None
        generates the synthetic handover study.
    seed : seed of the synthetic study (used only when ``path`` is None).

    Raises
    ------
    UserError
        ``"{path}: no such file or folder"`` or ``"{path}: no handover force data found
        (reason)"``.
    """
    from drake_prosthesis import datasets

    if path is None:
        return study_from_handover(datasets.generate_handover_study(seed=seed), synthetic=True)
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: no such file or folder")
    candidates = [path]
    if path.is_dir():
        files = sorted(p for p in path.iterdir() if p.suffix == ".npz")
        candidates = [p for p in files if "handover" in p.name.lower()] + [
            p for p in files if "handover" not in p.name.lower()]
    last_err: Exception | None = None
    for cand in candidates:
        try:
            data = datasets.load(cand)
        except Exception as err:  # noqa: BLE001 - report the loader's reason below
            last_err = err
            continue
        if hasattr(data, "trials") and data.trials and hasattr(data.trials[0], "forces"):
            return study_from_handover(data)
    raise UserError(f"{path}: no handover force data found ({last_err})")


# ----------------------------------------------------------------------------------------------
# pipeline


def _no_log(message: str) -> None:
    pass


def _evaluation_types(labels: Sequence[str], n_top: int = 6) -> list[str]:
    """The six most frequent grasp types plus lateral (thesis 4.1.1)."""
    types, counts = np.unique(np.asarray(labels, dtype=str), return_counts=True)
    order = [types[i] for i in np.argsort(-counts, kind="stable")][:n_top]
    if "lateral" in types and "lateral" not in order:
        order.append("lateral")
    return [str(t) for t in order]


def _write_json(path: Path, obj) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(obj, indent=2, default=_json_default))
    tmp.replace(path)


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o)}")


def _side(ours, thesis) -> dict:
    return {"ours_synthetic": ours, "thesis": thesis}


def run_force_pipeline(
    study: ForceStudy,
    out: str | Path,
    epochs: int = DEFAULT_EPOCHS,
    n_time: int = 50,
    seed: int = 0,
    device: str = "auto",
    batch_size: int = 32,
    figures: bool = True,
    progress: bool = False,
    log: Callable[[str], None] | None = None,
) -> dict:
    """Run all chapter-4 stages on ``study`` and write models, figures and metrics to ``out``.

    Parameters
    ----------
    study : handover forces (N) over time (s) with grasp types.
    out : folder to write into (created); a checkpoint there resumes the LSTM training.
    epochs : LSTM epochs per phase, pre-training and training (thesis 1500).
    n_time : samples per demonstration on the relative-time grid.
    seed : seed of the discriminability folds, the GMMs, the LSTM and the generated patterns.
    device : torch device for the LSTM: ``"auto"`` (a GPU when present), ``"cpu"``, ``"cuda"``.
    batch_size : LSTM batch size.
    figures : write the PNG figures into ``out/figures``.
    progress : show the LSTM training's progress bar.
    log : receives one line per stage (default: nothing).

    Returns
    -------
    The metrics also written to ``out/metrics.json``: ``static``, ``reproduction`` (errors in N
    and in % of the maximum force), ``dynamic_training``, ``epsilon`` and ``timing_s`` (wall
    clock per stage), each headline number as ``{"ours_synthetic": ..., "thesis": ...}``. Also
    written: ``analysis.json``, ``contact_patterns.txt``, ``temporal_model.npz``,
    ``dynamic_model.pt`` and ``dynamic_checkpoint.pt``.
    """
    from drake_prosthesis.synergies import force_eval as fp
    from drake_prosthesis.synergies.force_dynamic import (
        DynamicForceSynergies,
        DynamicForceSynergyConfig,
    )
    from drake_prosthesis.synergies.force_eval import reproduction_error
    from drake_prosthesis.synergies.force_temporal import TemporalForceSynergies

    log = log or _no_log
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig_dir = out / "figures"
    labels = np.asarray(study.grasp_types, dtype=str)
    tag = "synthetic" if study.synthetic else "recorded"
    metrics: dict = {
        "data": {"source": tag, "n_grasps": len(labels), "n_grasp_types": len(set(labels)),
                 **study.description},
        "note": ("'ours_synthetic' values come from synthetic data and do not reproduce the "
                 "thesis' human recordings" if study.synthetic else
                 "values from the given recordings; key name kept for a stable schema"),
    }
    metrics_path = out / "metrics.json"

    # 1. analysis ----------------------------------------------------------------------------
    timing: dict[str, float] = {}
    t_stage = time.perf_counter()
    log("[1/4] contact patterns, correlations, static force synergies")
    static = stable_grasp_forces(study.forces)
    eval_types = _evaluation_types(labels)
    table = contact_pattern_table(static, labels, types=eval_types)
    pcc = pearson_correlation(static)
    pca = StaticForceSynergies().fit(static)
    names = pad_names()
    i_pp, m_pp, palm = names.index("index PP"), names.index("middle PP"), names.index("palm distal")
    try:
        disc = discriminability_index(static, labels, seed=seed)
        disc_d = {"percent": disc.percent, "accuracy": disc.accuracy,
                  "grasp_types": disc.grasp_types, "confusion": disc.confusion}
    except UserError as err:
        disc, disc_d = None, {"skipped": str(err)}
    mean_syn = pca.mean_synergies_by_type(static, labels)
    analysis = {
        "pads": names,
        "contact_patterns": {"grasp_types": table.grasp_types, "contact": table.contact,
                             "frequency": table.frequency, "counts": table.counts,
                             "agreement_with_thesis_table_4_2": table.agreement_with_thesis()},
        "pearson_correlation": pcc,
        "static_pca": {"cumulative_explained_variance": pca.cumulative_explained_variance_,
                       "n_synergies_90pct": pca.n_synergies_},
        "mean_synergies_by_type": {g: v for g, v in mean_syn.items() if g in eval_types},
        "discriminability": disc_d,
    }
    _write_json(out / "analysis.json", analysis)
    (out / "contact_patterns.txt").write_text(table.to_text() + "\n")
    metrics["static"] = {
        "n_synergies_90pct": _side(pca.n_synergies_, THESIS_VALUES["static_pca_n_synergies_90pct"]),
        "pcc_index_pp_palm_distal": _side(_nan_none(pcc[i_pp, palm]),
                                          THESIS_VALUES["pcc_index_pp_palm_distal"]),
        "pcc_middle_pp_palm_distal": _side(_nan_none(pcc[m_pp, palm]),
                                           THESIS_VALUES["pcc_middle_pp_palm_distal"]),
        "discriminability_percent": _side(None if disc is None else disc.percent,
                                          THESIS_VALUES["discriminability_percent"]),
        "contact_pattern_agreement_with_table_4_2": table.agreement_with_thesis(),
    }
    _write_json(metrics_path, metrics)
    if figures:
        fp.plot_contact_patterns(table, fig_dir / "contact_patterns.png", source=tag)
        fp.plot_correlation(pcc, names, fig_dir / "pearson_correlation.png", source=tag)
        fp.plot_explained_variance(pca, fig_dir / "explained_variance.png", source=tag)
        fp.plot_mean_synergies({g: mean_syn[g] for g in eval_types},
                               fig_dir / "mean_synergies.png", source=tag)

    # 2. temporal -----------------------------------------------------------------------------
    timing["analysis"], t_stage = time.perf_counter() - t_stage, time.perf_counter()
    log("[2/4] temporal force synergies (PCA on all samples + GMR per grasp type)")
    x = relative_time_sequences(study.forces, study.times, n_time)
    temporal = TemporalForceSynergies(n_synergies=pca.n_synergies_, n_time=n_time, seed=seed)
    temporal.fit(x, labels)
    temporal.save(out / "temporal_model.npz", metadata={"data": tag})
    if figures:
        fp.plot_gmr(temporal, eval_types, fig_dir / "temporal_gmr.png", source=tag)
        fp.plot_synergy_trajectories(
            temporal.trajectories(x), labels, eval_types, fig_dir / "static_trajectories.png",
            f"Synergy trajectories in the static space ({tag} data)")

    # 3. dynamic ------------------------------------------------------------------------------
    timing["temporal"], t_stage = time.perf_counter() - t_stage, time.perf_counter()
    log(f"[3/4] dynamic force synergies (LSTM autoencoder, {epochs} + {epochs} epochs)")
    cfg = DynamicForceSynergyConfig(pretrain_epochs=epochs, train_epochs=epochs,
                                    batch_size=batch_size, seed=seed)
    dynamic = DynamicForceSynergies(cfg, device=device)
    dynamic.fit(x, labels, checkpoint_dir=out, progress=progress)
    if getattr(dynamic, "resumed_from_epoch_", None) is not None:
        log(f"      resumed from epoch {dynamic.resumed_from_epoch_}")
    dynamic.save(out / "dynamic_model.pt", metadata={"data": tag})
    if figures:
        fp.plot_training(dynamic.history_, fig_dir / "dynamic_training.png")
        fp.plot_synergy_trajectories(
            dynamic.encode(x)[0], labels, eval_types, fig_dir / "dynamic_trajectories.png",
            f"Mean trajectories in the dynamic synergy space ({tag} data)")

    # 4. evaluation ---------------------------------------------------------------------------
    timing["dynamic"], t_stage = time.perf_counter() - t_stage, time.perf_counter()
    log("[4/4] evaluation")
    max_force = float(x.max())
    orig, rec_static = temporal.reproduce(x)
    err_static = reproduction_error(orig, rec_static, labels, max_force)
    test = dynamic.split_["test"]
    err_dyn = reproduction_error(x[test], dynamic.reproduce(x[test]), labels[test], max_force)
    metrics["reproduction"] = {
        "definition": "mean |f - f_hat| over pads and time samples; % of the maximum force",
        "max_force_n": _side(max_force, THESIS_VALUES["max_grasp_force_n"]),
        "static_error_n": _side(err_static.error_n, THESIS_VALUES["static_reproduction_error_n"]),
        "static_error_percent": _side(err_static.percent,
                                      THESIS_VALUES["static_reproduction_error_percent"]),
        "dynamic_test_error_n": _side(err_dyn.error_n,
                                      THESIS_VALUES["dynamic_reproduction_error_n"]),
        "dynamic_test_error_percent": _side(err_dyn.percent,
                                            THESIS_VALUES["dynamic_reproduction_error_percent"]),
        "static_per_type_percent": {g: err_static.per_type_percent[g] for g in eval_types},
        "dynamic_per_type_percent": {g: err_dyn.per_type_percent.get(g) for g in eval_types},
        "dynamic_test_size": int(test.size),
    }
    metrics["dynamic_training"] = {
        "epochs": {"pretrain": cfg.pretrain_epochs, "train": cfg.train_epochs,
                   "thesis": [1500, 1500]},
        "final_val_reproduction_mse_normalised": dynamic.history_.val_reproduction[-1]
        if dynamic.history_.val_reproduction else None,
        "device": dynamic.device_,
    }
    _write_json(metrics_path, metrics)
    if figures:
        fp.plot_reproduction(err_static, err_dyn, eval_types, fig_dir / "reproduction_error.png",
                             source=tag)
        g0 = "palmar pinch" if "palmar pinch" in eval_types else eval_types[0]
        demo = x[np.flatnonzero(labels == g0)[0]]
        fp.plot_generated(demo, temporal.generate(g0, 1, seed=seed)[0],
                          dynamic.generate(g0, 1, seed=seed)[0], names, g0,
                          fig_dir / "generated_patterns.png")

    if study.frames is None:
        metrics["epsilon"] = {"skipped": "no hand model pad frames for this data"}
    else:
        eps = _epsilon_stage(study, labels, eval_types, dynamic, x, seed)
        metrics["epsilon"] = {
            "generated": _side(eps.generated_mean, THESIS_VALUES["epsilon_generated"]),
            "demonstrated": _side(eps.demonstrated_mean, THESIS_VALUES["epsilon_demonstrated"]),
            "per_type_generated": eps.per_type_generated,
            "per_type_demonstrated": eps.per_type_demonstrated,
            "n_grasps": eps.n_grasps,
        }
        if figures:
            fp.plot_epsilon(eps, fig_dir / "epsilon.png", source=tag)
    timing["evaluation"] = time.perf_counter() - t_stage
    metrics["timing_s"] = timing
    _write_json(metrics_path, metrics)
    log("stage times: " + ", ".join(f"{k} {v:.0f} s" for k, v in timing.items()))
    log(f"wrote {metrics_path}")
    return metrics


def _nan_none(v: float):
    return None if not np.isfinite(v) else float(v)


def _epsilon_stage(study, labels, eval_types, dynamic, x, seed, max_grasps: int = 75):
    """Final forces generated from the dynamic space vs demonstrated, on the same hand pose."""
    from drake_prosthesis.synergies.force_eval import compare_epsilon

    rng = np.random.default_rng(seed)
    idx = np.flatnonzero(np.isin(labels, eval_types))
    idx = np.sort(rng.permutation(idx)[:max_grasps])  # thesis: 75 simulated grasps
    gen = np.stack([dynamic.generate(labels[i], 1, seed=seed + int(i))[0, -1] for i in idx])
    demo = x[idx, -1]
    return compare_epsilon(gen, demo, labels[idx], lambda j: study.frames(int(idx[j])))
