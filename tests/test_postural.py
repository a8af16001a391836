"""Postural synergies: PCA baseline and the synergy autoencoder (thesis 3.1)."""

import numpy as np
import pytest
import torch

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.postural import (
    PosturalPCA, SynergyAutoencoder, cross_validate, reproduction_error_deg,
    train_test_split_postures)

torch.set_num_threads(1)


def known_rank_data(rank=3, n=300, d=16, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, rank)) @ rng.normal(size=(rank, d)) + 0.5


def nonlinear_manifold(n=400, seed=0):
    """Postures on a curved 2-D manifold: two arcs of 115 deg mixed into 16 joints."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1, 1, (n, 2))
    feats = np.column_stack([np.cos(2 * u[:, 0]), np.sin(2 * u[:, 0]),
                             np.cos(2 * u[:, 1]), np.sin(2 * u[:, 1])])
    return feats @ rng.normal(size=(4, 16)) * 0.3 + 0.005 * rng.normal(size=(n, 16))


def typed_data(n_per_type=40, seed=0):
    """Three grasp types, closure depending on a size parameter."""
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(3, 16))
    X, types, size = [], [], []
    for k, name in enumerate(["cylindrical", "pinch", "spherical"]):
        eta = rng.uniform(0.1, 0.5, n_per_type)
        X.append(centres[k] - eta[:, None] * 1.5 + 0.05 * rng.normal(size=(n_per_type, 16)))
        types += [name] * n_per_type
        size.append(eta)
    return np.concatenate(X), np.array(types), np.concatenate(size)


def test_pca_explained_variance_on_known_rank():
    X = known_rank_data(rank=3)
    pca = PosturalPCA(n_synergies=3).fit(X)
    assert pca.explained_variance_ratio_.sum() == pytest.approx(1.0, abs=1e-9)
    pca2 = PosturalPCA(n_synergies=2).fit(X)
    assert pca2.explained_variance_ratio_.sum() < 0.999
    assert np.allclose(pca.reconstruct(X), X, atol=1e-9)


def test_autoencoder_beats_pca2_on_nonlinear_manifold():
    X = nonlinear_manifold()
    pca_err = reproduction_error_deg(X, PosturalPCA(2).fit(X).reconstruct(X)).mean()
    ae = SynergyAutoencoder(n_synergies=2, use_size=False, beta=0.0, gamma=0.0,
                            hidden_layer_sizes=(16,), noise_std=0.02, n_epochs=150,
                            batch_size=64).fit(X)
    ae_err = reproduction_error_deg(X, ae.reconstruct(X)).mean()
    assert ae_err < 0.8 * pca_err, (ae_err, pca_err)


def test_threefold_loss_terms_equal_definitions():
    X, types, size = typed_data(10)
    ae = SynergyAutoencoder(n_synergies=3, n_epochs=1).fit(X, types, size)
    yi, yj, yh = X[[0, 1]], X[[2, 3]], X[[10, 25]]
    noise = np.array([[0.01, -0.02, 0.03], [0.0, 0.05, -0.01]])
    total, terms = ae.threefold_loss(yi, yj, yh, size[[0, 1]], noise)
    a_i, a_j, a_h = ae.transform(yi), ae.transform(yj), ae.transform(yh)
    rec = ae.inverse_transform(a_i + noise, size[[0, 1]])
    assert terms.reconstruction == pytest.approx(np.mean(np.degrees(rec - yi) ** 2), rel=1e-9)
    assert terms.same_type == pytest.approx(np.mean((a_i - a_j) ** 2), rel=1e-9)
    assert terms.different_type == pytest.approx(np.mean((a_i - a_h) ** 2), rel=1e-9)
    expected = 1.0 * terms.reconstruction + 0.5 * terms.same_type - 0.15 * terms.different_type
    assert terms.total == pytest.approx(expected, rel=1e-9)
    assert float(total.detach()) == pytest.approx(expected, rel=1e-9)


def test_training_clusters_types_and_generation_follows_size(tmp_path):
    X, types, size = typed_data(40)
    ae = SynergyAutoencoder(n_synergies=3, n_epochs=60, batch_size=32,
                            warmup_epochs=10).fit(X, types, size)
    classes, D = ae.cluster_distances()
    assert list(classes) == ["cylindrical", "pinch", "spherical"]
    off_diag = D[~np.eye(3, dtype=bool)]
    assert off_diag.min() > 0.2  # clusters well apart relative to the synergy space
    small = ae.generate("pinch", diameter=0.1 * 0.18, hand_length_m=0.18, rng=0, n_samples=20)
    large = ae.generate("pinch", diameter=0.5 * 0.18, hand_length_m=0.18, rng=0, n_samples=20)
    assert small.shape == (20, 16)
    # in the constructed data closure falls by 1.5 rad per unit size: 0.4 -> 0.6 rad
    assert np.mean(small - large) == pytest.approx(0.6, abs=0.2)
    # reproducible with a seed
    assert np.array_equal(ae.generate("pinch", 0.05, rng=3), ae.generate("pinch", 0.05, rng=3))


def test_save_load_round_trip(tmp_path):
    X, types, size = typed_data(10)
    ae = SynergyAutoencoder(n_synergies=3, n_epochs=3).fit(X, types, size)
    ae.save(tmp_path / "m", extra_metadata={"synthetic": True})
    back = SynergyAutoencoder.load(tmp_path / "m")
    assert np.allclose(back.transform(X), ae.transform(X))
    assert np.allclose(back.reconstruct(X, size), ae.reconstruct(X, size))
    assert np.allclose(back.generate("pinch", 0.04, rng=1), ae.generate("pinch", 0.04, rng=1))
    assert back.metadata_["hyper_parameters"]["n_synergies"] == 3
    assert back.metadata_["training_data_hash"] == ae.training_data_hash_
    assert back.metadata_["synthetic"] is True
    with pytest.raises(UserError, match="not a saved synergy autoencoder"):
        SynergyAutoencoder.load(tmp_path / "missing")


def test_clear_errors_for_bad_input():
    X, types, size = typed_data(5)
    with pytest.raises(UserError, match="16 joint angles"):
        SynergyAutoencoder(n_epochs=1).fit(X, types, size).transform(X[:, :15])
    with pytest.raises(UserError, match="size"):
        SynergyAutoencoder(n_epochs=1).fit(X, types)  # size-conditioned needs sizes
    with pytest.raises(UserError, match="grasp_type must have shape"):
        SynergyAutoencoder(n_epochs=1).fit(X, types[:3], size)
    ae = SynergyAutoencoder(n_epochs=1).fit(X, types, size)
    with pytest.raises(UserError, match="unknown grasp type 'lateral'"):
        ae.generate("lateral", 0.05)
    with pytest.raises(UserError, match="diameter"):
        ae.generate("pinch", -1.0)
    with pytest.raises(UserError, match="NaN"):
        ae.transform(np.full((1, 16), np.nan))


def test_split_and_cross_validation_helpers():
    X, types, size = typed_data(20)
    tr, te = train_test_split_postures(len(X), types, test_size=0.1)
    assert len(te) == 6 and len(set(tr) & set(te)) == 0
    assert sorted(set(types[te])) == ["cylindrical", "pinch", "spherical"]  # stratified
    cv = cross_validate(lambda: PosturalPCA(2), X, types, n_splits=10)
    assert len(cv["folds"]) == 10
    assert set(cv["per_type_deg"]) == {"cylindrical", "pinch", "spherical"}
    assert all(v > 0 for v in cv["per_type_deg"].values())


def test_synergies_import_without_drake_or_torch():
    import subprocess
    import sys

    code = ("import sys, drake_prosthesis.synergies; "
            "print('pydrake' in sys.modules, 'torch' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_shipped_default_model_generates_prosthesis_grasps():
    from drake_prosthesis.synergies.postural import load_default_model
    from drake_prosthesis.synergies.prosthesis_mapping import posture_to_motor_targets

    model = load_default_model()
    assert model.metadata_["trained_on"] == "synthetic data"
    assert model.n_synergies == 3 and model.use_size
    small = [posture_to_motor_targets(model.generate("cylindrical", 0.02, rng=i)[0])[1]
             for i in range(5)]
    large = [posture_to_motor_targets(model.generate("cylindrical", 0.10, rng=i)[0])[1]
             for i in range(5)]
    assert np.mean(small) > np.mean(large)  # fingers close further on thinner objects
