"""Contact patterns, correlations, static force synergies and discriminability (thesis 4.1-4.2)."""

import numpy as np
import pytest
from test_force_toydata import TOY_TYPES, make_sequences

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force import (
    THESIS_TABLE_4_2,
    StaticForceSynergies,
    contact_pattern_table,
    contact_patterns,
    discriminability_index,
    pad_names,
    pearson_correlation,
    relative_time_sequences,
    resample_relative_time,
    stable_grasp_forces,
    transmitted_information,
)


def test_contact_threshold_is_strictly_above_one_newton():
    f = np.zeros((1, 18))
    f[0, :4] = [0.5, 1.0, 1.0001, 20.0]
    c = contact_patterns(f)
    assert c[0, :4].tolist() == [False, False, True, True]
    assert not c[0, 4:].any()
    assert contact_patterns(f, threshold_n=0.4)[0, 0]


def test_contact_table_recovers_known_patterns_and_matches_thesis_table():
    x, y = make_sequences(n_per_type=8)
    table = contact_pattern_table(stable_grasp_forces(list(x)), y)
    assert table.pads == pad_names() and len(table.pads) == 18
    for j, g in enumerate(table.grasp_types):
        assert np.flatnonzero(table.contact[:, j]).tolist() == TOY_TYPES[g]
    # The toy types were built from Table 4.2, so agreement is complete.
    assert table.agreement_with_thesis() == {g: 1.0 for g in TOY_TYPES}
    text = table.to_text()
    assert "thumb DP" in text and "n=8" in text


def test_contact_table_majority_vote():
    f = np.zeros((4, 18))
    f[:3, 5] = 2.0  # pad 5 in contact in 3 of 4 grasps
    f[:1, 6] = 2.0  # pad 6 in 1 of 4
    table = contact_pattern_table(f, ["a"] * 4)
    assert table.contact[5, 0] and not table.contact[6, 0]
    assert table.frequency[5, 0] == pytest.approx(0.75)


def test_thesis_table_lists_seven_types():
    assert len(THESIS_TABLE_4_2) == 7
    assert all(0 in pads for pads in THESIS_TABLE_4_2.values())  # thumb DP everywhere
    names = pad_names()
    lateral = {names[i] for i in THESIS_TABLE_4_2["lateral"]}
    assert lateral == {"thumb DP", "index DP", "index MP", "middle PP", "ring MP", "ring PP"}
    # parallel extension and prismatic 3 finger share a pattern (thesis 4.1.2)
    assert THESIS_TABLE_4_2["parallel extension"] == THESIS_TABLE_4_2["prismatic 3 finger"]


def test_pearson_on_constructed_correlated_data():
    rng = np.random.default_rng(1)
    n = 4000
    base = rng.uniform(0, 10, n)
    f = rng.uniform(0, 10, (n, 18))
    rho = 0.8
    f[:, 4] = base
    f[:, 14] = rho * (base - 5) / np.std(base) + np.sqrt(1 - rho**2) * rng.standard_normal(n)
    f[:, 1] = 20.0 - base  # perfectly anti-correlated with pad 4
    pcc = pearson_correlation(f)
    assert pcc.shape == (18, 18)
    assert np.allclose(pcc, pcc.T)
    assert pcc[4, 14] == pytest.approx(rho, abs=0.03)
    assert pcc[4, 1] == pytest.approx(-1.0, abs=1e-9)
    assert abs(pcc[0, 2]) < 0.1
    assert np.allclose(np.diag(pcc), 1.0)
    assert np.allclose(pcc, np.corrcoef(f.T))


def test_pearson_constant_pad_is_nan_not_a_number():
    f = np.random.default_rng(0).uniform(0, 5, (20, 18))
    f[:, 13] = 0.0
    pcc = pearson_correlation(f)
    assert np.isnan(pcc[13, 0]) and pcc[13, 13] == 1.0


@pytest.mark.parametrize("rank", [3, 8])
def test_pca_k_for_90_percent_on_known_rank(rank):
    rng = np.random.default_rng(rank)
    basis = np.linalg.qr(rng.standard_normal((18, 18)))[0][:, :rank].T  # orthonormal rows
    # Equal variance per direction: k - 1 directions explain (k-1)/k < 90 %, so k = rank.
    s = rng.standard_normal((5000, rank))
    f = 10 + s @ basis
    pca = StaticForceSynergies().fit(f)
    assert pca.cumulative_explained_variance_[rank - 1] == pytest.approx(1.0, abs=1e-9)
    assert pca.n_synergies_ == rank
    assert pca.cumulative_explained_variance_[rank - 2] < 0.9
    assert pca.n_for_variance(0.999999) == rank
    pca_full = StaticForceSynergies(n_synergies=rank).fit(f)
    rec = pca_full.inverse_transform(pca_full.transform(f))
    assert np.allclose(rec, f, atol=1e-8)


def test_pca_dominant_direction_sets_k():
    rng = np.random.default_rng(0)
    f = np.zeros((1000, 18))
    f[:, 0] = 10 * rng.standard_normal(1000)  # 100 variance
    f[:, 1:] = 0.3 * rng.standard_normal((1000, 17))  # 17 * 0.09 = 1.5 variance
    pca = StaticForceSynergies().fit(f)
    assert pca.n_synergies_ == 1
    assert abs(pca.components_[0, 0]) > 0.99


def test_mean_synergies_by_type_normalised():
    x, y = make_sequences(n_per_type=6)
    static = stable_grasp_forces(list(x))
    pca = StaticForceSynergies(n_synergies=3).fit(static)
    means = pca.mean_synergies_by_type(static, y)
    m = np.array(list(means.values()))
    assert m.shape == (4, 3)
    assert np.allclose(np.abs(m).max(axis=0), 1.0)


def test_discriminability_separable_and_random():
    x, y = make_sequences(n_per_type=15)
    res = discriminability_index(stable_grasp_forces(list(x)), y)
    assert res.percent == pytest.approx(100.0)
    assert res.accuracy == 1.0 and res.max_bits == pytest.approx(2.0)
    rng = np.random.default_rng(0)
    noise = rng.uniform(0, 5, (200, 18))
    labels = rng.choice(["a", "b", "c", "d"], 200)
    assert discriminability_index(noise, labels).percent < 15.0


def test_transmitted_information_definition():
    assert transmitted_information(np.eye(4) * 5) == pytest.approx((2.0, 2.0))
    mi, h = transmitted_information(np.ones((2, 2)))
    assert mi == pytest.approx(0.0) and h == pytest.approx(1.0)


def test_resampling_to_relative_time():
    t = np.array([0.0, 1.0, 3.0])
    f = np.zeros((3, 18))
    f[:, 0] = [0.0, 1.0, 3.0]
    r = resample_relative_time(t, f, 4)
    assert np.allclose(r[:, 0], [0.0, 1.0, 2.0, 3.0])
    stacked = relative_time_sequences([f, f[:2]], [t, t[:2]], n_time=5)
    assert stacked.shape == (2, 5, 18)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros((5, 17)), "18 pad forces"),
        (np.zeros(18), "2 dimensions"),
        (np.full((5, 18), np.nan), "NaN"),
    ],
)
def test_clear_errors_for_bad_forces(bad, match):
    with pytest.raises(UserError, match=match):
        contact_patterns(bad)
    with pytest.raises(UserError, match=match):
        StaticForceSynergies().fit(bad)


def test_errors_for_labels_and_times():
    with pytest.raises(UserError, match="one label per grasp"):
        contact_pattern_table(np.zeros((3, 18)), ["a", "b"])
    with pytest.raises(UserError, match="strictly increasing"):
        resample_relative_time(np.array([0.0, 0.0]), np.zeros((2, 18)))
    with pytest.raises(UserError, match="not fitted"):
        StaticForceSynergies().transform(np.zeros((2, 18)))
