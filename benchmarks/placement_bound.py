"""How much could any palm placement near the transferred one gain? An upper bound, not a method.

Reads a finished ``drake-prosthesis evaluate generated-grasps`` folder and simulates every grasp
that lost points again with the prosthesis palm shifted from its transferred pose: along the palm
normal (towards the object and away from it) and along the distal axis, the motor targets, the
sweep and everything else unchanged. For each grasp it prints the scores over the grid (-1: the
simulation refused or failed at that pose) and the best; the total of the best scores is what a placement chosen per grasp *by looking at the
simulated outcome* would reach. That is an oracle (it picks with the result), so it bounds what a
placement rule of this kind can do; it is never used to place a grasp.

    .venv/bin/python benchmarks/placement_bound.py out/generated_grasps [--workers 2] [--out bound.json]
        [--tilt-deg 20] [--keys cylindrical/spoon/training/0 ...] [--contact-mode fidelity]

The evaluation's config (contact mode, step, seed) is read from the folder's ``run_config.json``;
``--contact-mode`` simulates the grid in the other mode instead (at the evaluation's default step).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

#: Palm shifts back along its normal, away from the object (negative: towards it), and along
#: its distal axis (positive: towards the fingertips), m.
NORMAL_SHIFTS_M = (-0.01, 0.0, 0.015, 0.03, 0.045)
DISTAL_SHIFTS_M = (-0.02, 0.0, 0.02)


def _poses(X, tilt_deg: float):
    """(label dict, palm pose) of the grid around palm pose ``X``: shifts back along the normal
    times shifts along the distal axis, or, with ``tilt_deg``, times tilts of the palm about its
    own x and y axes through the grasp centre (the distal shift then 0)."""
    import math

    from pydrake.math import RigidTransform, RollPitchYaw

    from drake_prosthesis.plant.prosthesis_hand import dimensions_for

    R = np.asarray(X.rotation().matrix())
    g = np.asarray(dimensions_for("female").grasp_center())
    for dn in NORMAL_SHIFTS_M:
        if not tilt_deg:
            for dx in DISTAL_SHIFTS_M:
                p = np.asarray(X.translation()) - dn * R[:, 2] + dx * R[:, 0]  # +z_P: volar, towards the object
                yield {"back_m": dn, "distal_m": dx}, RigidTransform(X.rotation(), p)
            continue
        for roll in (-tilt_deg, 0.0, tilt_deg):
            for pitch in (-tilt_deg, 0.0, tilt_deg):
                X_PT = RigidTransform(g) @ RigidTransform(RollPitchYaw(math.radians(roll), math.radians(pitch), 0.0),
                                                         np.zeros(3)) @ RigidTransform(-g)
                X_t = X @ X_PT
                p = np.asarray(X_t.translation()) - dn * np.asarray(X_t.rotation().matrix())[:, 2]
                yield {"back_m": dn, "roll_deg": roll, "pitch_deg": pitch}, RigidTransform(X_t.rotation(), p)


def shifted_scores(args) -> dict:
    """Scores of one grasp row over the grid (:func:`_poses`)."""
    row, config_dict, tilt_deg = args

    from drake_prosthesis.plant.forearm import pose_from_list, pose_to_list
    from drake_prosthesis.simulation.run import run_scenario
    from drake_prosthesis.study.generated_grasps import GeneratedGraspConfig, grasp_scenario

    config = GeneratedGraspConfig(**config_dict)
    grid = []
    for label, X in _poses(pose_from_list(row["palm_pose"]), tilt_deg):
        place = {"approach": row["approach"], "hand_yaw_deg": row.get("hand_yaw_deg", 0.0),
                 "palm_pose": pose_to_list(X), "close_rise_m": row.get("close_rise_m") or 0.0}
        try:
            score = int(run_scenario(grasp_scenario(row, config, place), progress=False,
                                     monitors=True).report["score"])
        except Exception as err:  # a pose the scenario refuses
            print(f"{row['key']}: {type(err).__name__}: {err}", file=sys.stderr)
            score = -1
        grid.append({**label, "score": score})
    best = max(grid, key=lambda g: g["score"])
    return {"key": row["key"], "score": int(row["score"]), "best": best, "grid": grid}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="a finished evaluate generated-grasps --out folder")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="write the bound and every grid as JSON here")
    ap.add_argument("--tilt-deg", type=float, default=0.0,
                    help="instead of the distal shifts, tilt the palm by this much about its x and y axes "
                         "through the grasp centre (-T, 0, T each)")
    ap.add_argument("--keys", nargs="*", default=None, help="only these grasps (their keys in grasps.jsonl)")
    ap.add_argument("--contact-mode", choices=("fast", "fidelity"), default=None,
                    help="simulate the grid in this contact mode (default: the evaluation's; its own step)")
    args = ap.parse_args()
    folder = Path(args.folder)
    rows = [json.loads(line) for line in (folder / "grasps.jsonl").read_text().splitlines() if line.strip()]
    config = json.loads((folder / "run_config.json").read_text())["config"]
    override = bool(args.contact_mode) and args.contact_mode != config.get("contact_mode")
    if override:
        config = {**config, "contact_mode": args.contact_mode, "time_step": None}
    if config.get("placement") != "human":
        sys.exit(f"{folder}: the bound is for the human placement (placement: {config.get('placement')})")
    lost = [r for r in rows if r["score"] < 4 and r.get("palm_pose") and (args.keys is None or r["key"] in args.keys)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        results = list(pool.map(shifted_scores, [(r, config, args.tilt_deg) for r in lost]))
    total = sum(r["score"] for r in rows)
    bound = total + sum(max(r["best"]["score"] - r["score"], 0) for r in results)
    n = 4 * len(rows)
    other = (f"tilts about the palm's x and y axes {-args.tilt_deg:g}, 0, {args.tilt_deg:g} deg" if args.tilt_deg
             else f"distal {[v * 1e3 for v in DISTAL_SHIFTS_M]} mm")
    print(f"shifts: back along the palm normal {[v * 1e3 for v in NORMAL_SHIFTS_M]} mm x {other}; "
          f"{len(lost)} grasps that lost points; "
          f"{time.perf_counter() - t0:.0f} s on {args.workers} workers")
    for r in results:
        scores = " ".join(str(g["score"]) for g in r["grid"])
        b = r["best"]
        where = ", ".join(f"{k[:-2]} {v * 1e3:+.0f} mm" if k.endswith("_m") else f"{k[:-4]} {v:+.0f} deg"
                          for k, v in b.items() if k != "score")
        best = f"best {b['score']} ({where})" if b["score"] > r["score"] else "no pose of the grid does better"
        print(f"  {r['key']:42s} {r['score']} -> {best}   grid {scores}")
    print(f"the transferred placement: {total}/{n} ({100 * total / n:.1f} %); the best shift per grasp "
          f"(an oracle): {bound}/{n} ({100 * bound / n:.1f} %)"
          + (f" (the grid in {config['contact_mode']}, the other grasps' scores as the folder's run has them)"
             if override else ""))
    if args.out:
        Path(args.out).write_text(json.dumps({"points": total, "bound": bound, "max": n, "grasps": results}, indent=1))


if __name__ == "__main__":
    main()
