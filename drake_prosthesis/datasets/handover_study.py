"""Synthetic handover force study (thesis 4.1.1).

8 subjects in pairs (presenter / receiver), the objects and fill levels of thesis Table 4.1,
466 grasps of 16 grasp types. For every grasp the hand model closes onto the object, the
18 pads (thesis Fig. 4.1) that touch it form the contact pattern, and the normal forces follow
the load: the grip must hold the object's weight against friction with the subject's safety
margin (Johansson & Westling 1984), shared over the touching pads by how firmly each presses.
Each trial runs from first contact to the stable grasp: pads load in closing order, overshoot
and settle, with Tekscan-like noise.
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.datasets.data import ForceTrial, HandoverForceData
from drake_prosthesis.datasets.grasp_synthesis import (
    HANDOVER_TYPES, pad_contacts, synthesize_grasp,
)
from drake_prosthesis.plant.human_hand import PRESSURE_PADS_18, HumanHand
from drake_prosthesis.datasets.motion import minimum_jerk
from drake_prosthesis.datasets.study_objects import get_object
from drake_prosthesis.datasets.static_study import _bar
from drake_prosthesis.datasets.subjects import sample_subjects, trial_style

SAMPLING_RATE_HZ = 100.0
GRAVITY = 9.81
FORCE_NOISE_N = 0.08
PAD_SATURATION_N = 45.0
HANDOVER_HAND_LENGTH_MEAN_M, HANDOVER_HAND_LENGTH_SD_M = 0.19, 0.012  # not reported

#: Thesis Table 4.1: object -> {configuration: mass kg}; shapes from shared/objects.md.
HANDOVER_OBJECTS: dict[str, dict[str, float]] = {
    "bowl": {"E": 0.163, "F": 0.297},
    "brush": {"HO": 0.075, "TU": 0.075},
    "champagne glass": {"E": 0.031, "HF": 0.071, "F": 0.138},
    "clear plastic cup": {"E": 0.018, "HF": 0.082, "F": 0.142},
    "hammer": {"HO": 0.796, "TU": 0.796},
    "mug": {"E": 0.107, "HF": 0.278, "F": 0.423},
    "pasta box": {"E": 0.046, "HF": 0.324, "F": 0.497},
    "pen": {"HO": 0.016, "TU": 0.016},
    "pitcher handle": {"E": 0.125, "HF": 0.715},
    "plate": {"E": 0.087},
    "red plastic cup": {"E": 0.027, "HF": 0.225, "F": 0.389},
    "screwdriver": {"HO": 0.159, "TU": 0.159},
    "softball": {"HO": 0.138},
    "wine glass stem": {"E": 0.151, "HF": 0.207, "F": 0.277},
}
HANDOVER_OBJECT_LABEL = {"pitcher handle": "pitcher", "wine glass stem": "wineglass"}

#: Grasp counts per type (sum 466). Fig. 4.3 is not available as numbers: six types have more
#: than 30 grasps and seven are pooled as "others" there; the counts below respect that.
HANDOVER_TYPE_COUNTS: dict[str, int] = {
    "power small diameter": 95, "tripod": 70, "palmar pinch": 60, "parallel extension": 55,
    "prismatic 3 finger": 45, "power disk": 40, "lateral": 25, "index finger extension": 22,
    "medium wrap": 18, "adduction grip": 8, "middle palmar pinch": 6, "tripod variation": 6,
    "power sphere": 5, "power large diameter": 5, "little palmar pinch": 3, "fixed hook": 3,
}

#: Which objects each grasp type is used on.
TYPE_OBJECTS: dict[str, list[str]] = {
    "power small diameter": ["hammer", "screwdriver", "brush", "pitcher handle", "pen"],
    "tripod": ["pen", "screwdriver", "champagne glass", "wine glass stem", "brush"],
    "palmar pinch": ["pen", "plate", "bowl", "pasta box", "clear plastic cup"],
    "parallel extension": ["pasta box", "plate", "bowl", "mug", "red plastic cup"],
    "prismatic 3 finger": ["red plastic cup", "clear plastic cup", "mug", "pasta box",
                           "champagne glass"],
    "power disk": ["bowl", "mug", "red plastic cup", "clear plastic cup"],
    "lateral": ["plate", "pen", "pasta box"],
    "index finger extension": ["screwdriver", "hammer", "brush"],
    "medium wrap": ["mug", "red plastic cup", "clear plastic cup", "pitcher handle"],
    "adduction grip": ["pen", "champagne glass"],
    "middle palmar pinch": ["pen", "wine glass stem"],
    "tripod variation": ["pen", "champagne glass"],
    "power sphere": ["softball"],
    "power large diameter": ["red plastic cup", "mug"],
    "little palmar pinch": ["wine glass stem"],
    "fixed hook": ["pitcher handle", "mug"],
}
_PAD_WEIGHT = np.array([1.6, 0.7] + [1.2, 0.9, 0.8] + [1.0, 0.8, 0.7] + [0.8, 0.6, 0.6]
                       + [0.6, 0.4, 0.4] + [1.0, 0.7, 0.6, 0.5])


def generate_handover_study(seed: int = 0, n_grasps: int = 466, n_subjects: int = 8,
                            progress: bool = False) -> HandoverForceData:
    """Generate the synthetic handover force study.

    Parameters
    ----------
    seed : int
    n_grasps : int
        Thesis: 466. Smaller values keep the type proportions (at least one of each type
        when ``n_grasps >= 16``).
    n_subjects : int
        Thesis: 8 (4 pairs).
    progress : bool

    Returns
    -------
    HandoverForceData
        ``forces (T, 18)`` N per trial, first contact -> stable grasp.
    """
    if n_grasps < 1 or n_subjects < 2:
        raise ValueError("need n_grasps >= 1 and n_subjects >= 2 (subjects work in pairs)")
    rng = np.random.default_rng([seed, 466])
    types = _type_list(n_grasps, rng)
    subjects = sample_subjects(seed + 4001, n_subjects, HANDOVER_HAND_LENGTH_MEAN_M,
                               HANDOVER_HAND_LENGTH_SD_M)
    hands = [HumanHand(s.hand_length_m) for s in subjects]
    trials = []
    bar = _bar(n_grasps, "handover study", progress)
    for i, gt in enumerate(types):
        pair = int(rng.integers(n_subjects // 2))
        role = "presenter" if rng.random() < 0.5 else "receiver"
        si = 2 * pair + (0 if role == "presenter" else 1)
        obj_name = TYPE_OBJECTS[gt][int(rng.integers(len(TYPE_OBJECTS[gt])))]
        configs = HANDOVER_OBJECTS[obj_name]
        fill = list(configs)[int(rng.integers(len(configs)))]
        trials.append(_one_trial(subjects[si], hands[si], gt, obj_name, fill, configs[fill],
                                 role, rng))
        bar.update(1)
    bar.close()
    meta = {
        "kind": "handover", "synthetic": True, "seed": int(seed),
        "provenance": "drake_prosthesis synthetic handover force study (stand-in for thesis "
                      "4.1.1); hand model contacts + load-driven force model; not human data",
        "pad_names": list(PRESSURE_PADS_18), "sampling_rate_hz": SAMPLING_RATE_HZ,
        "contact_threshold_n": 1.0,
        "study_reference": {"thesis_section": "4.1.1", "n_grasps": 466, "n_subjects": 8,
                            "n_grasp_types": 16, "max_force_n": 32.4},
        "type_counts_note": "Fig. 4.3 frequencies approximated (six types > 30 grasps)",
    }
    return HandoverForceData(trials=trials, metadata=meta)


def _type_list(n: int, rng: np.random.Generator) -> list[str]:
    names = list(HANDOVER_TYPE_COUNTS)
    counts = np.array([HANDOVER_TYPE_COUNTS[t] for t in names], float)
    if n == 466:
        k = counts.astype(int)
    else:
        k = np.floor(counts / counts.sum() * n).astype(int)
        if n >= len(names):
            k = np.maximum(k, 1)
        while k.sum() > n:
            k[np.argmax(k)] -= 1
        while k.sum() < n:
            k[np.argmax(counts / counts.sum() * n - k)] += 1
    out = [t for t, c in zip(names, k) for _ in range(c)]
    rng.shuffle(out)
    return out


def _one_trial(subj, hand, gt, obj_name, fill, mass, role, rng) -> ForceTrial:
    obj = get_object(obj_name)
    template = HANDOVER_TYPES[gt]
    res = synthesize_grasp(template, obj, hand, trial_style(subj, rng))
    touching, close = pad_contacts(res, obj, hand)
    if not touching.any():  # a grasp always has at least thumb and one finger on the object
        touching[[0, 2]] = True
        close[[0, 2]] = 0.5
    # Required normal force: weight over friction, with the subject's safety margin;
    # tool use (hammering, writing) grips harder, a receiver slightly softer.
    margin = rng.lognormal(np.log(3.2), 0.2) * subj.force_gain
    if fill == "TU":
        margin *= 1.8
    if role == "receiver":
        margin *= 0.85
    load = margin * mass * GRAVITY / obj.friction
    share = np.where(touching, _PAD_WEIGHT * (0.4 + close), 0.0)
    share *= rng.lognormal(0.0, 0.35, 18)
    share /= share.sum()
    # every touching pad presses with at least a light contact force; the load adds on top
    floor = np.where(touching, _PAD_WEIGHT * rng.uniform(1.0, 3.0, 18) * subj.force_gain, 0.0)
    final = floor + load * share
    # Contacts from self-contact with the palm carry a small force.
    palm_self = touching & (close == 0.0)
    final[palm_self] = np.minimum(final[palm_self], rng.uniform(1.2, 3.0, palm_self.sum()))
    # Light touches just below the 1 N contact threshold for near-miss pads.
    near = (~touching) & (rng.random(18) < 0.12)
    final[near] = rng.uniform(0.1, 0.8, near.sum())
    duration = float(np.clip(rng.normal(0.7, 0.15) / subj.speed, 0.35, 1.3))
    n = int(round(duration * SAMPLING_RATE_HZ)) + 1
    tau = np.linspace(0.0, 1.0, n)[:, None]
    # pads load in closing order: power grasps from the palm out, precision from the tips
    order = np.linspace(0.0, 1.0, 18)
    if template.is_power:
        order = order[::-1]
    onset = np.where(final > 0, 0.35 * order * rng.uniform(0.5, 1.0, 18), 1.0)
    onset[np.argmax(final)] = 0.0  # first contact at t = 0
    rise = minimum_jerk((tau - onset) / np.clip(0.55 - onset, 0.1, None))
    overshoot = rng.uniform(0.05, 0.3) * np.exp(-((tau - 0.6) / 0.12) ** 2)
    forces = final * (rise * (1.0 + overshoot))
    forces = forces + rng.normal(0.0, FORCE_NOISE_N, forces.shape)
    forces = np.clip(forces, 0.0, PAD_SATURATION_N)
    return ForceTrial(times=np.arange(n) / SAMPLING_RATE_HZ, forces=forces, grasp_type=gt,
                      object_name=HANDOVER_OBJECT_LABEL.get(obj_name, obj_name),
                      fill_level=fill, object_mass_kg=float(mass), subject=subj.index,
                      role=role)
