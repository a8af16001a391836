"""Synthetic kinematic grasp study (thesis 3.2.3).

15 subjects (hand length 188 +/- 15 mm), 30 objects, all 33 GRASP taxonomy types (each on at
least one object by at least six subjects), 3 repetitions -> 2736 grasps. Each trial runs from
the flat hand on the table to the final grasp: 22 joint trajectories with human timing and a
7-D hand pose (position + quaternion) for a top or side approach.
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.datasets.data import KinematicGraspData, KinematicTrial
from drake_prosthesis.datasets.grasp_synthesis import GRASP_TAXONOMY, synthesize_grasp
from drake_prosthesis.plant.human_hand import HUMAN_JOINTS_22, LOWER_22, UPPER_22, HumanHand
from drake_prosthesis.datasets.motion import finger_trajectory, minimum_jerk, quat_from_rpy
from drake_prosthesis.datasets.study_objects import get_object
from drake_prosthesis.datasets.static_study import _bar
from drake_prosthesis.datasets.subjects import sample_subjects, trial_style

KINEMATIC_HAND_LENGTH_MEAN_M, KINEMATIC_HAND_LENGTH_SD_M = 0.188, 0.015  # thesis 3.2.3
SAMPLING_RATE_HZ = 100.0
JOINT_NOISE_RAD = np.deg2rad(0.5)

#: (grasp type, object) pairs; 30 distinct objects, every taxonomy type at least once.
TYPE_OBJECT_PAIRS: list[tuple[str, str]] = [
    ("large diameter", "coffee can"), ("large diameter", "chips can"),
    ("small diameter", "hammer"), ("small diameter", "banana"),
    ("medium wrap", "mustard bottle"), ("medium wrap", "cola bottle"),
    ("power disk", "tuna fish can"), ("power disk", "bowl"),
    ("power sphere", "apple"), ("power sphere", "softball"),
    ("index finger extension", "screwdriver"), ("index finger extension", "brush"),
    ("adducted thumb", "hammer"), ("light tool", "spoon"), ("light tool", "marker"),
    ("fixed hook", "pitcher handle"), ("fixed hook", "mug"), ("palmar", "book"),
    ("ring", "cola bottle"), ("sphere 3 finger", "orange"), ("sphere 3 finger", "tennis ball"),
    ("extension type", "book"), ("extension type", "plate"),
    ("sphere 4 finger", "apple"), ("sphere 4 finger", "orange"), ("distal type", "spoon"),
    ("adduction grip", "pen"), ("adduction grip", "marker"), ("tripod variation", "marker"),
    ("lateral", "credit card"), ("lateral", "key"), ("stick", "pen"), ("ventral", "marker"),
    ("lateral tripod", "key"), ("palmar pinch", "dice"), ("palmar pinch", "key"),
    ("tip pinch", "marble"), ("tip pinch", "key"), ("inferior pincer", "marble"),
    ("prismatic 2 finger", "credit card"), ("prismatic 2 finger", "pen"),
    ("tripod", "toy block"), ("tripod", "golf ball"), ("prismatic 3 finger", "toy block"),
    ("prismatic 3 finger", "phone"), ("quadpod", "tennis ball"), ("quadpod", "toy block"),
    ("prismatic 4 finger", "book"), ("prismatic 4 finger", "phone"),
    ("precision disk", "jar lid"), ("precision disk", "tuna fish can"),
    ("precision sphere", "golf ball"), ("precision sphere", "orange"),
    ("writing tripod", "pen"), ("writing tripod", "marker"),
    ("parallel extension", "book"), ("parallel extension", "plate"),
    ("palmar pinch", "spoon"), ("tripod", "dice"), ("lateral", "plate"),
    ("large diameter", "water glass"), ("small diameter", "spoon"),
    ("power disk", "jar lid"), ("medium wrap", "water glass"),
]


def _approaches(obj_name: str, grasp: str) -> tuple[str, ...]:
    obj = get_object(obj_name)
    if obj.shape == "sphere" or GRASP_TAXONOMY[grasp].placement == "disk":
        return ("top",)
    if obj.shape == "box" and min(obj.size_m) < 0.01:
        return ("top",)
    if obj.shape == "cylinder" and obj.size_m[1] > 1.5 * obj.size_m[0]:
        return ("side", "top")
    return ("top", "side")


def generate_kinematic_study(seed: int = 0, n_subjects: int = 15, n_repetitions: int = 3,
                             pairs_per_subject: int | None = None, progress: bool = False
                             ) -> KinematicGraspData:
    """Generate the synthetic kinematic grasp study.

    Parameters
    ----------
    seed : int
    n_subjects, n_repetitions : int
        Thesis: 15 and 3.
    pairs_per_subject : int, optional
        (type, object) combinations per subject; default gives the thesis' 2736 grasps for
        15 subjects x 3 repetitions (912 subject-combinations).
    progress : bool

    Returns
    -------
    KinematicGraspData
    """
    n_pairs = len(TYPE_OBJECT_PAIRS)
    subjects = sample_subjects(seed + 3002, n_subjects, KINEMATIC_HAND_LENGTH_MEAN_M,
                               KINEMATIC_HAND_LENGTH_SD_M)
    if pairs_per_subject is None:
        per = np.full(n_subjects, 912 // 15)
        per[: 912 % 15] += 1  # 61 x 12 + 60 x 3 = 912
        per = per[:n_subjects] if n_subjects <= 15 else np.full(n_subjects, 61)
    else:
        per = np.full(n_subjects, pairs_per_subject)
    per = np.minimum(per, n_pairs)
    bar = _bar(int(per.sum()) * n_repetitions, "kinematic study", progress)
    trials: list[KinematicTrial] = []
    for subj, k in zip(subjects, per):
        rng = np.random.default_rng([seed, subj.seed, 32])
        hand = HumanHand(subj.hand_length_m)
        chosen = np.sort(rng.choice(n_pairs, size=int(k), replace=False))
        side_pref = rng.uniform(0.3, 0.7)
        for pi in chosen:
            grasp, obj_name = TYPE_OBJECT_PAIRS[pi]
            options = _approaches(obj_name, grasp)
            for rep in range(n_repetitions):
                approach = options[0] if len(options) == 1 else (
                    "side" if rng.random() < side_pref else "top")
                trials.append(_one_trial(subj, hand, grasp, obj_name, approach, rep, rng))
                bar.update(1)
    bar.close()
    meta = {
        "kind": "kinematic", "synthetic": True, "seed": int(seed),
        "provenance": "drake_prosthesis synthetic kinematic grasp study (stand-in for thesis "
                      "3.2.3); not human data",
        "joint_names": list(HUMAN_JOINTS_22), "sampling_rate_hz": SAMPLING_RATE_HZ,
        "hand_pose": "[x, y, z] m of the hand frame relative to its start pose on the table "
                     "(x forward, z up), quaternion [w, x, y, z] of its rotation",
        "study_reference": {"thesis_section": "3.2.3", "n_grasps": 2736, "n_subjects": 15,
                            "n_objects": 30, "hand_length_mm": [188.0, 15.0]},
    }
    return KinematicGraspData(trials=trials, metadata=meta)


def _one_trial(subj, hand, grasp, obj_name, approach, rep, rng) -> KinematicTrial:
    template = GRASP_TAXONOMY[grasp]
    obj = get_object(obj_name)
    res = synthesize_grasp(template, obj, hand, trial_style(subj, rng))
    duration = float(np.clip(rng.normal(1.3, 0.12) / subj.speed, 0.8, 2.2))
    n = int(round(duration * SAMPLING_RATE_HZ)) + 1
    q = finger_trajectory(res.posture, res.preshape, n, rng,
                          aperture_peak=float(np.clip(rng.normal(0.64, 0.04), 0.5, 0.78)))
    noise = rng.normal(0.0, JOINT_NOISE_RAD, q.shape)
    noise[0] = noise[-1] = 0.0  # start and end rows are the flat hand and the final grasp
    q = np.clip(q + noise, LOWER_22, UPPER_22)  # marker/glove noise, anatomically bounded
    tau = np.linspace(0.0, 1.0, n)
    s = minimum_jerk(tau / 0.85)  # the reach ends before the fingers settle
    target = np.array([rng.normal(0.35, 0.03), rng.normal(0.0, 0.04), 0.0])
    lift = rng.normal(0.10, 0.02) * np.sin(np.pi * s)  # hand lifts off the table and descends
    if approach == "top":
        target[2] = 0.5 * obj.size_m[-1] + rng.normal(0.05, 0.01)
        end_rpy = np.deg2rad([rng.normal(10.0, 10.0), rng.normal(20.0, 8.0), rng.normal(0, 15)])
    else:
        target[2] = 0.5 * min(obj.size_m[-1], 0.15) + rng.normal(0.02, 0.01)
        end_rpy = np.deg2rad([rng.normal(75.0, 12.0), rng.normal(5.0, 5.0), rng.normal(0, 10)])
    pos = s[:, None] * target + np.stack([np.zeros(n), np.zeros(n), lift], 1)
    rpy = minimum_jerk((tau - 0.05) / 0.75)[:, None] * end_rpy
    pose = np.concatenate([pos, quat_from_rpy(rpy)], axis=1)
    return KinematicTrial(times=np.arange(n) / SAMPLING_RATE_HZ, joints=q, hand_pose=pose,
                          grasp_type=grasp, grasp_group=template.group, approach=approach,
                          object_name=obj_name, subject=subj.index,
                          hand_length_m=subj.hand_length_m, repetition=rep)
