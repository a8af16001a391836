"""Synthetic demonstrations for the human grasp database (thesis 5.3).

5 subjects, 29 objects, grasped from the top and from the side where the object allows (flat
and spherical objects: top only), 2 repetitions -> 510 grasps. A glove records 16 joint angles
and an IMU on the back of the hand the wrist orientation; middle-fingertip and thumb-tip
trajectories follow by forward kinematics of the recorded angles, as they would for real data.
For top grasps the wrist turns (pronates) early in the motion and stops before the fingers are
halfway closed; for side grasps it barely moves (thesis 5.3.1, Alg. 2).
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.datasets.data import ProsthesisDemo, ProsthesisDemoData
from drake_prosthesis.datasets.grasp_synthesis import GRASP_TAXONOMY, synthesize_grasp
from drake_prosthesis.plant.human_hand import (
    FINGERS, GLOVE_JOINTS_16, HumanHand, human_from_glove,
)
from drake_prosthesis.datasets.motion import finger_trajectory, minimum_jerk
from drake_prosthesis.datasets.study_objects import get_object
from drake_prosthesis.datasets.static_study import _bar, measure_glove
from drake_prosthesis.datasets.subjects import sample_subjects, trial_style

SAMPLING_RATE_HZ = 100.0
IMU_NOISE_RAD = np.deg2rad(0.5)
# hand length of the database subjects is not reported; the static study's cohort is used
DEMO_HAND_LENGTH_MEAN_M, DEMO_HAND_LENGTH_SD_M = 0.185, 0.015

#: object -> (grasp type used, approaches allowed). 22 objects both ways, 7 top only.
DEMO_OBJECTS: dict[str, tuple[str, tuple[str, ...]]] = {
    "banana": ("small diameter", ("top", "side")),
    "pitcher handle": ("medium wrap", ("top", "side")),
    "mustard bottle": ("large diameter", ("top", "side")),
    "tomato soup can": ("large diameter", ("top", "side")),
    "potted meat can": ("large diameter", ("top", "side")),
    "chips can": ("large diameter", ("top", "side")),
    "coffee can": ("large diameter", ("top", "side")),
    "cola bottle": ("large diameter", ("top", "side")),
    "fizzy tablets": ("small diameter", ("top", "side")),
    "water glass": ("large diameter", ("top", "side")),
    "mug": ("large diameter", ("top", "side")),
    "spoon": ("small diameter", ("top", "side")),
    "screwdriver": ("small diameter", ("top", "side")),
    "hammer": ("small diameter", ("top", "side")),
    "brush": ("small diameter", ("top", "side")),
    "marker": ("small diameter", ("top", "side")),
    "wood block": ("large diameter", ("top", "side")),
    "powdered sugar box": ("large diameter", ("top", "side")),
    "rusk box": ("large diameter", ("top", "side")),
    "band-aid package": ("prismatic 2 finger", ("top", "side")),
    "green soup packet": ("prismatic 2 finger", ("top", "side")),
    "pasta box": ("large diameter", ("top", "side")),
    "bowl": ("power disk", ("top",)),
    "tuna fish can": ("power disk", ("top",)),
    "plate": ("precision disk", ("top",)),
    "credit card": ("lateral", ("top",)),
    "pear": ("power sphere", ("top",)),
    "apple": ("power sphere", ("top",)),
    "lemon": ("power sphere", ("top",)),
}


def generate_prosthesis_demos(seed: int = 0, n_subjects: int = 5, n_repetitions: int = 2,
                              objects: list[str] | None = None, progress: bool = False
                              ) -> ProsthesisDemoData:
    """Generate the synthetic grasp-database demonstrations.

    Parameters
    ----------
    seed : int
    n_subjects, n_repetitions : int
        Thesis: 5 subjects; 2 repetitions give its 510 grasps over 51 object-approach pairs.
    objects : list of str, optional
        Subset of :data:`DEMO_OBJECTS`.
    progress : bool

    Returns
    -------
    ProsthesisDemoData
    """
    names = list(objects or DEMO_OBJECTS)
    bad = [o for o in names if o not in DEMO_OBJECTS]
    if bad:
        raise ValueError(f"unknown demo object(s) {bad}; known: {sorted(DEMO_OBJECTS)}")
    subjects = sample_subjects(seed + 5003, n_subjects, DEMO_HAND_LENGTH_MEAN_M,
                               DEMO_HAND_LENGTH_SD_M)
    configs = [(o, a) for o in names for a in DEMO_OBJECTS[o][1]]
    bar = _bar(len(configs) * n_subjects * n_repetitions, "prosthesis demos", progress)
    trials: list[ProsthesisDemo] = []
    for subj in subjects:
        rng = np.random.default_rng([seed, subj.seed, 53])
        hand = HumanHand(subj.hand_length_m)
        for obj_name, approach in configs:
            obj = get_object(obj_name)
            template = GRASP_TAXONOMY[DEMO_OBJECTS[obj_name][0]]
            for rep in range(n_repetitions):
                trials.append(_one_demo(subj, hand, obj, template, approach, rep, rng))
                bar.update(1)
    bar.close()
    meta = {
        "kind": "prosthesis_demos", "synthetic": True, "seed": int(seed),
        "provenance": "drake_prosthesis synthetic grasp-database demonstrations (stand-in for "
                      "thesis 5.3); not human data",
        "joint_names": list(GLOVE_JOINTS_16), "sampling_rate_hz": SAMPLING_RATE_HZ,
        "frames": "middle_tip/thumb_tip in the hand frame (x distal, y radial, z dorsal); "
                  "wrist_rpy: roll about the forearm axis (positive = pronation), pitch, yaw",
        "study_reference": {"thesis_section": "5.3", "n_grasps": 510, "n_subjects": 5,
                            "n_objects": 29},
    }
    return ProsthesisDemoData(trials=trials, metadata=meta)


def _one_demo(subj, hand, obj, template, approach, rep, rng) -> ProsthesisDemo:
    res = synthesize_grasp(template, obj, hand, trial_style(subj, rng))
    duration = float(np.clip(rng.normal(1.6, 0.15) / subj.speed, 0.9, 2.6))
    n = int(round(duration * SAMPLING_RATE_HZ)) + 1
    q22 = finger_trajectory(res.posture, res.preshape, n, rng,
                            aperture_peak=float(np.clip(rng.normal(0.62, 0.04), 0.5, 0.75)))
    q16 = measure_glove(q22, subj, rng)
    fk = hand.fingertips(human_from_glove(q16))
    tau = np.linspace(0.0, 1.0, n)
    rpy = np.zeros((n, 3))
    if approach == "top":  # pronate early, stop before the fingers are halfway closed
        roll = np.deg2rad(rng.normal(80.0, 8.0))
        t_end = float(np.clip(rng.normal(0.45, 0.05), 0.3, 0.55))
        rpy[:, 0] = roll * minimum_jerk(tau / t_end)
        rpy[:, 1] = np.deg2rad(rng.normal(-15.0, 5.0)) * minimum_jerk(tau / t_end)
    else:  # side: the wrist barely turns
        rpy[:, 0] = np.deg2rad(rng.normal(0.0, 3.0)) * minimum_jerk(tau)
        rpy[:, 1] = np.deg2rad(rng.normal(-5.0, 3.0)) * minimum_jerk(tau)
    rpy[:, 2] = np.deg2rad(rng.normal(0.0, 5.0)) * minimum_jerk(tau)
    rpy = rpy + rng.normal(0.0, IMU_NOISE_RAD, rpy.shape)
    return ProsthesisDemo(
        times=np.arange(n) / SAMPLING_RATE_HZ, joints=q16,
        middle_tip=fk[:, FINGERS.index("middle")], thumb_tip=fk[:, 0],
        middle_finger_length_m=hand.finger_length("middle"),
        thumb_length_m=hand.finger_length("thumb"), wrist_rpy=rpy, object_name=obj.name,
        approach=approach, subject=subj.index, hand_length_m=subj.hand_length_m,
        repetition=rep)
