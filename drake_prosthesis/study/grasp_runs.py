"""What the grasp evaluations share: the thesis 5.2 objects and the resumable run loop.

``evaluate generated-grasps`` (the prosthesis, :mod:`~drake_prosthesis.study.generated_grasps`)
and ``evaluate human-grasps`` (the simulated human hand, :mod:`~drake_prosthesis.study.human_grasps`)
run the same objects and write one JSON line per finished grasp, so an interrupted run resumes.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from drake_prosthesis.errors import UserError

#: Simulated model (``drake_prosthesis.plant.objects.OBJECTS``) of each demonstration object name.
SIM_MODEL_OF = {
    "band-aid package": "band_aid", "rusk box": "rusk", "green soup packet": "green_soup",
    "powdered sugar box": "powdered_sugar",
}


def sim_model_name(demo_name: str) -> str:
    """Simulated model of a demonstration object name (``"tomato soup can"`` -> ``tomato_soup_can``)."""
    return SIM_MODEL_OF.get(demo_name, demo_name.replace(" ", "_").replace("-", "_"))


@dataclass(frozen=True)
class EvaluationObject:
    """One (grasp type, object) of the evaluation.

    Attributes
    ----------
    grasp_type : cylindrical | spherical | disk | pinch
    name : the object's name in the demonstration data
    model : its simulated model in ``drake_prosthesis.plant.objects.OBJECTS``
    objects_set : "training" (static grasping study) or "novel" (thesis 5.2)
    also_in_training : a novel object that the (synthetic) training data also contains
    """

    grasp_type: str
    name: str
    model: str
    objects_set: str
    also_in_training: bool = False


def evaluation_objects(grasp_types: Sequence[str] | None = None,
                       objects: Sequence[str] | None = None) -> list[EvaluationObject]:
    """The thesis 5.2 objects: per type the ten static-study objects and three novel ones.

    ``objects`` (demonstration names or model names) restricts the list; an unknown name is a
    UserError listing the known ones.
    """
    from drake_prosthesis.datasets.static_study import STATIC_OBJECTS
    from drake_prosthesis.plant.objects import OBJECTS
    from drake_prosthesis.synergies.prosthesis_mapping import (
        NOVEL_OBJECTS_5_2, PROSTHESIS_GRASP_TYPES)

    types = list(grasp_types or PROSTHESIS_GRASP_TYPES)
    for gt in types:
        if gt not in PROSTHESIS_GRASP_TYPES:
            raise UserError(f"grasp type {gt!r} cannot be done by the prosthesis; "
                            f"choose from {', '.join(PROSTHESIS_GRASP_TYPES)}")
    rows = []
    for gt in types:
        training = list(STATIC_OBJECTS[gt])
        for kind, names in (("training", training), ("novel", NOVEL_OBJECTS_5_2[gt])):
            for name in names:
                model = sim_model_name(name)
                if model not in OBJECTS:
                    raise UserError(f"object {name!r} ({gt}) has no simulated model {model!r} in "
                                    "drake_prosthesis.plant.objects.OBJECTS")
                rows.append(EvaluationObject(gt, name, model, kind,
                                             kind == "novel" and name in training))
    if objects:
        wanted = set(objects)
        known = {r.name for r in rows} | {r.model for r in rows}
        unknown = sorted(wanted - known)
        if unknown:
            raise UserError(f"unknown evaluation object(s) {', '.join(map(repr, unknown))}; "
                            f"known: {', '.join(sorted({r.model for r in rows}))}")
        rows = [r for r in rows if r.name in wanted or r.model in wanted]
    return rows


def check_model_joints(model) -> None:
    """UserError unless the postural model decodes the 16 CyberGlove joints the hand models and the
    motor mapping read (``plant.human_hand.GLOVE_JOINTS_16``)."""
    from drake_prosthesis.plant.human_hand import GLOVE_JOINTS_16

    names = list((getattr(model, "metadata_", {}) or {}).get("joint_names") or [])
    n = getattr(model, "n_features_in_", len(GLOVE_JOINTS_16))
    if (names and names != list(GLOVE_JOINTS_16)) or n != len(GLOVE_JOINTS_16):
        shown = ", ".join(names[:4]) + (", ..." if len(names) > 4 else "") if names else f"{n} joints"
        raise UserError(f"the postural model was trained on other joints ({shown}); the grasp evaluations "
                        f"need the 16 glove joints {', '.join(GLOVE_JOINTS_16[:4])}, ...")


def _model_identity(model, model_dir: Path | None) -> dict:
    meta = getattr(model, "metadata_", {}) or {}
    h = hashlib.sha256(json.dumps(meta, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return {"dir": str(model_dir) if model_dir else "default (shipped)",
            "metadata_hash": h, "training_data_hash": meta.get("training_data_hash")}


def _read_done(path: Path) -> dict[str, dict]:
    """Finished grasps of ``grasps.jsonl``; a line cut by an interruption is dropped (that grasp
    is redone) and the file rewritten without it, so new lines append cleanly."""
    done = {}
    if not path.is_file():
        return done
    text = path.read_text()
    bad = False
    for line in text.splitlines():
        line = line.strip()
        if not line:
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            bad = True
            continue
        done[row["key"]] = row
    if bad or (text and not text.endswith("\n")):
        tmp = path.with_suffix(".jsonl.tmp")
        tmp.write_text("".join(json.dumps(r, default=float) + "\n" for r in done.values()))
        tmp.replace(path)
    return done


def check_run_config(out: Path, setup: dict) -> None:
    """Write ``out/run_config.json``, or refuse (UserError) a folder holding another evaluation."""
    path = out / "run_config.json"
    if not path.is_file():
        path.write_text(json.dumps(setup, indent=1) + "\n")
        return
    old = json.loads(path.read_text())
    if old != json.loads(json.dumps(setup)):
        diff = [k for k in setup.get("config", {}) if old.get("config", {}).get(k) != setup["config"][k]]
        what = ", ".join(diff) if diff else "the postural model or the method"
        raise UserError(f"{out} holds results of a different evaluation ({what} differ); "
                        "use another --out or delete that folder")


def run_resumable(plan: list[dict], results_path: Path, execute, progress: bool, desc: str) -> dict[str, dict]:
    """Run ``execute(grasp) -> row`` for every grasp of ``plan`` not yet in ``results_path``
    (one JSON line each, appended as it finishes); returns key -> row of all finished grasps."""
    done = _read_done(results_path)
    todo = [g for g in plan if g["key"] not in done]
    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=len(plan), initial=len(plan) - len(todo), unit="grasp", desc=desc)
    with results_path.open("a") as f:
        for g in todo:
            if bar is not None:
                bar.set_postfix_str(g["key"])
            row = execute(g)
            f.write(json.dumps(row, default=float) + "\n")
            f.flush()
            done[g["key"]] = row
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    return done
