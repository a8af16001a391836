"""Kinematic grasp synergies and arm synergies (thesis 3.2)."""

import numpy as np
import pytest

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.kinematic import ArmSynergies, KinematicSynergies


def rank_trajectories(rank=4, n=10, seed=0):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(rank, 22))
    trajs = []
    for _ in range(n):
        T = int(rng.integers(30, 60))
        s = np.linspace(0, 1, T)[:, None] * rng.normal(size=(1, rank)) \
            + 0.1 * np.sin(np.linspace(0, 3, T))[:, None]
        trajs.append(s @ B)
    return trajs


def test_kinematic_pca_explained_variance_of_known_rank():
    trajs = rank_trajectories(rank=4)
    ks = KinematicSynergies(n_synergies=4).fit(trajs)
    assert ks.full_explained_variance_ratio_[:4].sum() == pytest.approx(1.0, abs=1e-9)
    assert ks.n_synergies_for(0.999) <= 4
    assert np.allclose(ks.reproduction_error_pct(trajs), 0.0, atol=1e-8)
    ks2 = KinematicSynergies(n_synergies=2).fit(trajs)
    err = ks2.reproduction_error_pct(trajs)
    assert err.shape == (22,) and err.mean() > 0.1


def test_synergy_trajectories_keep_lengths_and_invert():
    trajs = rank_trajectories(rank=3, n=4)
    ks = KinematicSynergies(n_synergies=3).fit(trajs)
    S = ks.transform_trajectories(trajs)
    assert [len(s) for s in S] == [len(t) for t in trajs]
    assert S[0].shape[1] == 3
    assert np.allclose(ks.inverse_transform(S[1]), trajs[1], atol=1e-9)


def arm_trajectories(n_per=8, seed=0):
    """Top approaches come down from above, side approaches come in from the side."""
    rng = np.random.default_rng(seed)
    trajs, labels = [], []
    for approach in ("top", "side"):
        for _ in range(n_per):
            x = np.linspace(0, 1, 40)[:, None]
            start = rng.normal(scale=0.01, size=3) + [0.0, -0.3, 0.0]
            end = np.array([0.4, 0.0, 0.25]) if approach == "top" else np.array([0.35, 0.1, 0.1])
            pos = start + x * (end - start + 0.01 * rng.normal(size=3))
            angle = x[:, 0] * (np.pi / 2 if approach == "side" else 0.2)
            q = np.column_stack([np.cos(angle / 2), np.sin(angle / 2), 0 * angle, 0 * angle])
            if rng.random() < 0.5:
                q = -q  # same rotations, other hemisphere
            trajs.append(np.hstack([pos, q]))
            labels.append(approach)
    return trajs, labels


def test_arm_synergies_structure_by_approach_and_quaternion_sign():
    trajs, labels = arm_trajectories()
    arm = ArmSynergies(n_synergies=3).fit(trajs)
    assert arm.explained_variance_ratio_.sum() > 0.9
    err = arm.reproduction_error_position_orientation_pct(trajs)
    assert err["overall"] < 5.0
    structure = arm.approach_structure(trajs, labels)
    assert structure["silhouette"] > 0.7
    assert structure["mean_distance_fraction"] > 0.3
    # q and -q give the same synergies
    flipped = trajs[0].copy()
    flipped[:, 3:] *= -1
    assert np.allclose(arm.transform(flipped), arm.transform(trajs[0]))


def test_clear_errors_for_wrong_shapes():
    with pytest.raises(UserError, match=r"shape \(n_steps, 22\)"):
        KinematicSynergies().fit([np.zeros((10, 16))])
    with pytest.raises(UserError, match="not fitted"):
        KinematicSynergies().transform(np.zeros((3, 22)))
    with pytest.raises(UserError, match="non-zero"):
        ArmSynergies().fit([np.zeros((5, 7))])
