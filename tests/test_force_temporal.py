"""Temporal force synergies in the static space with a per-type GMR (thesis 4.3.1)."""

import numpy as np
import pytest
from test_force_toydata import make_sequences, toy_profile

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force_temporal import TemporalForceSynergies


@pytest.fixture(scope="module")
def fitted():
    x, y = make_sequences(n_per_type=10, n_time=30, noise_n=0.02)
    return x, y, TemporalForceSynergies(n_synergies=3, n_time=30).fit(x, y)


def test_pca_trained_on_all_time_samples(fitted):
    x, y, model = fitted
    s = model.trajectories(x)
    assert s.shape == (40, 30, 3)
    # every trajectory starts at the common "no contact" point (f(0) ~ 0 N)
    start = model.pca_.inverse_transform(s[:, 0])
    assert np.abs(start).max() < 0.5


def test_gmr_recovers_known_time_profile(fitted):
    x, y, model = fitted
    for g in ("tripod", "power small diameter"):
        e, var = model.expectation(g)
        assert e.shape == var.shape == (30, 3)
        assert np.all(var >= 0)
        # The demonstrations' mean synergy trajectory follows a known smoothstep in time.
        truth = model.trajectories(x[y == g]).mean(axis=0)
        scale = np.abs(truth).max()
        assert np.max(np.abs(e - truth)) < 0.1 * scale
        forces = model.pca_.inverse_transform(e)
        pad = 2  # index DP, in contact in every toy type
        prof = forces[:, pad] / forces[-1, pad]
        assert np.max(np.abs(prof - toy_profile(30))) < 0.1


def test_gmr_variance_grows_with_grasp_progress(fitted):
    _, _, model = fitted
    _, var = model.expectation("power small diameter")
    # amplitudes vary trial to trial, so the spread is small at contact and large at the end
    assert var[-1].sum() > 10 * var[0].sum()


def test_expectation_at_given_times(fitted):
    _, _, model = fitted
    e_grid, _ = model.expectation("tripod")
    e, v = model.expectation("tripod", np.array([0.0, 1.0]))
    assert e.shape == (2, 3)
    assert np.allclose(e[0], e_grid[0], atol=1e-9) and np.allclose(e[1], e_grid[-1], atol=1e-9)


def test_generate_and_reproduce(fitted):
    x, y, model = fitted
    g = model.generate("palmar pinch", n_samples=3, seed=1)
    assert g.shape == (3, 30, 18) and np.all(g >= 0)
    # a palmar pinch presses with thumb and index tips at the end
    assert g[:, -1, 0].min() > 1.0 and g[:, -1, 2].min() > 1.0
    orig, rec = model.reproduce(x)
    assert np.abs(orig - rec).mean() < 0.1


def test_save_load_roundtrip(fitted, tmp_path):
    x, y, model = fitted
    path = tmp_path / "temporal.npz"
    model.save(path, metadata={"data": "toy"})
    back = TemporalForceSynergies.load(path)
    assert back.metadata_["data"] == "toy"
    assert back.grasp_types_ == model.grasp_types_
    assert np.allclose(back.trajectories(x), model.trajectories(x))
    e1, v1 = back.expectation("tripod", np.array([0.3]))
    e2, v2 = model.expectation("tripod", np.array([0.3]))
    assert np.allclose(e1, e2) and np.allclose(v1, v2)


def test_errors(fitted, tmp_path):
    x, y, model = fitted
    with pytest.raises(UserError, match="unknown grasp type"):
        model.generate("hook")
    with pytest.raises(UserError, match="one grasp type per sequence"):
        TemporalForceSynergies().fit(x, y[:3])
    bad = x.copy()
    bad[0, 3, 4] = np.nan
    with pytest.raises(UserError, match="NaN"):
        TemporalForceSynergies().fit(bad, y)
    (tmp_path / "junk.npz").write_bytes(b"not a model")
    with pytest.raises(UserError, match="not a temporal force synergy model"):
        TemporalForceSynergies.load(tmp_path / "junk.npz")
