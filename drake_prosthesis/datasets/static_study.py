"""Synthetic static grasp study (thesis 3.1.2).

15 subjects (hand length 180.2 +/- 16.9 mm), 5 grasp types x 10 objects x 3 repetitions =
2250 postures of the 16 CyberGlove joints. Each posture is the hand model closed onto the
object primitive, measured by a glove with a residual per-subject calibration error and
sensor noise.
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.datasets.data import STATIC_GRASP_TYPES, StaticGraspData
from drake_prosthesis.datasets.grasp_synthesis import STATIC_TYPES, synthesize_grasp
from drake_prosthesis.plant.human_hand import (
    GLOVE_FROM_HUMAN, GLOVE_JOINTS_16, LOWER_22, UPPER_22, HumanHand, glove_from_human,
)
from drake_prosthesis.datasets.study_objects import get_object
from drake_prosthesis.datasets.subjects import Subject, sample_subjects, trial_style

# Thesis 3.1.2: subject statistics.
STATIC_HAND_LENGTH_MEAN_M = 0.1802
STATIC_HAND_LENGTH_SD_M = 0.0169
GLOVE_NOISE_RAD = np.deg2rad(1.0)  # CyberGlove sensor resolution/repeatability scale

#: Ten objects per grasp type, spanning the sizes the grasp type is used for.
STATIC_OBJECTS: dict[str, list[str]] = {
    "cylindrical": ["spoon", "marker", "broom handle", "hammer", "banana", "potted meat can",
                    "mustard bottle", "tomato soup can", "chips can", "coffee can"],
    "spherical": ["marble", "golf ball", "strawberry", "plum", "lemon", "tennis ball", "pear",
                  "orange", "apple", "softball"],
    "disk": ["masking tape", "shoe polish tin", "jar lid", "water glass", "mug",
             "tuna fish can", "coaster", "lid large", "cd", "bowl"],
    "pinch": ["pen", "eraser", "green soup packet", "dice", "marker", "band-aid package",
              "toy block", "rusk box", "powdered sugar box", "wood block"],
    "lateral": ["paper sheet", "ticket", "credit card", "envelope", "key", "ruler",
                "cardboard", "cracker", "phone", "chocolate bar"],
}


def _glove_limits() -> tuple[np.ndarray, np.ndarray]:
    lo = np.minimum(GLOVE_FROM_HUMAN * LOWER_22, GLOVE_FROM_HUMAN * UPPER_22).sum(axis=1)
    hi = np.maximum(GLOVE_FROM_HUMAN * LOWER_22, GLOVE_FROM_HUMAN * UPPER_22).sum(axis=1)
    return lo, hi


#: Range of each glove angle implied by the anatomical limits, rad, shape (16,).
GLOVE_LOWER_16, GLOVE_UPPER_16 = _glove_limits()


def measure_glove(q22: np.ndarray, subject: Subject, rng: np.random.Generator) -> np.ndarray:
    """What a calibrated CyberGlove reports for postures ``(..., 22)``: ``(..., 16)`` rad.

    Residual calibration error of the subject (gain, offset) plus white sensor noise, clipped
    to the calibrated range.
    """
    g = glove_from_human(q22)
    g = g * subject.glove_gain + subject.glove_offset_rad
    g = g + rng.normal(0.0, GLOVE_NOISE_RAD, g.shape)
    return np.clip(g, GLOVE_LOWER_16, GLOVE_UPPER_16)


def generate_static_study(seed: int = 0, n_subjects: int = 15, n_repetitions: int = 3,
                          objects_per_type: int = 10, grasp_types: list[str] | None = None,
                          progress: bool = False) -> StaticGraspData:
    """Generate the synthetic static grasp study.

    Parameters
    ----------
    seed : int
        Everything is determined by the seed.
    n_subjects, n_repetitions, objects_per_type : int
        Study size (thesis: 15, 3, 10 -> 2250 postures).
    grasp_types : list of str, optional
        Subset of :data:`STATIC_GRASP_TYPES`.
    progress : bool
        Show a progress bar.

    Returns
    -------
    StaticGraspData
        ``postures`` (N, 16) rad, labels and metadata (``synthetic: True``).
    """
    types = list(grasp_types or STATIC_GRASP_TYPES)
    bad = [t for t in types if t not in STATIC_TYPES]
    if bad:
        raise ValueError(f"unknown static grasp type(s) {bad}; known: {STATIC_GRASP_TYPES}")
    if not 1 <= objects_per_type <= 10:
        raise ValueError("objects_per_type must be in 1..10")
    subjects = sample_subjects(seed, n_subjects, STATIC_HAND_LENGTH_MEAN_M,
                               STATIC_HAND_LENGTH_SD_M)
    rows: dict[str, list] = {k: [] for k in ("q", "t", "o", "d", "h", "s", "r")}
    total = n_subjects * len(types) * objects_per_type * n_repetitions
    bar = _bar(total, "static study", progress)
    for subj in subjects:
        rng = np.random.default_rng([seed, subj.seed])
        hand = HumanHand(subj.hand_length_m)
        for gt in types:
            for name in STATIC_OBJECTS[gt][:objects_per_type]:
                obj = get_object(name)
                for rep in range(n_repetitions):
                    res = synthesize_grasp(STATIC_TYPES[gt], obj, hand, trial_style(subj, rng))
                    rows["q"].append(measure_glove(res.posture, subj, rng))
                    rows["t"].append(gt)
                    rows["o"].append(name)
                    rows["d"].append(obj.diameter_m)
                    rows["h"].append(subj.hand_length_m)
                    rows["s"].append(subj.index)
                    rows["r"].append(rep)
                    bar.update(1)
    bar.close()
    meta = {
        "kind": "static",
        "synthetic": True,
        "seed": int(seed),
        "provenance": "drake_prosthesis synthetic static grasp study (stand-in for thesis "
                      "3.1.2); hand model closed onto object primitives; not human data",
        "units": {"postures": "rad", "object_diameter_m": "m", "hand_length_m": "m"},
        "joint_names": list(GLOVE_JOINTS_16),
        "n_subjects": n_subjects,
        "study_reference": {"thesis_section": "3.1.2", "n_postures": 2250, "n_subjects": 15,
                            "hand_length_mm": [180.2, 16.9]},
        "grasp_types": types,
    }
    return StaticGraspData(
        postures=np.asarray(rows["q"], dtype=float), grasp_type=np.asarray(rows["t"]),
        object_name=np.asarray(rows["o"]), object_diameter_m=np.asarray(rows["d"]),
        hand_length_m=np.asarray(rows["h"]), subject=np.asarray(rows["s"], dtype=int),
        repetition=np.asarray(rows["r"], dtype=int), metadata=meta)


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def _bar(total: int, desc: str, on: bool):
    if not on:
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, desc=desc, unit="grasp")
