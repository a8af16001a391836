"""Evaluation of force synergies and the ``train force`` command (thesis 4.3.4)."""

import json
import sys
import types

import numpy as np
import pytest
import torch
from test_force_toydata import make_sequences

from drake_prosthesis.errors import UserError
from drake_prosthesis.cli import build_parser
from drake_prosthesis.synergies import force_pipeline
from drake_prosthesis.synergies.force_eval import (
    compare_epsilon,
    final_force_epsilon,
    reproduction_error,
)

torch.set_num_threads(1)


def test_reproduction_error_in_newton_and_percent():
    a = np.zeros((3, 4, 18))
    a[:, :, 0] = 10.0
    b = a.copy()
    b[0] += 0.5  # demo 0 ("x") off by 0.5 N on every pad
    b[2, :, 1] += 1.8  # demo 2 ("y") off by 1.8 N on one pad: 0.1 N mean
    err = reproduction_error(a, b, ["x", "x", "y"])
    assert err.max_force_n == 10.0
    assert err.per_type_n == pytest.approx({"x": 0.25, "y": 0.1})
    assert err.error_n == pytest.approx((0.5 + 0 + 0.1) / 3)
    assert err.percent == pytest.approx(100 * err.error_n / 10.0)
    assert reproduction_error(a, b, ["x"] * 3, max_force_n=32.4).percent == pytest.approx(
        100 * err.error_n / 32.4)
    with pytest.raises(UserError, match="shapes differ"):
        reproduction_error(a, b[:2], ["x"] * 3)


@pytest.fixture
def fake_quality(monkeypatch):
    """A stand-in grasp quality module that records what it is given."""
    calls = []

    def ferrari_canny_l1(points, normals, mu, num_edges=8, torque_scale=None):
        calls.append((np.array(points), np.array(normals), mu))
        return float(len(points))

    mod = types.ModuleType("drake_prosthesis.metrics.epsilon")
    mod.ferrari_canny_l1 = ferrari_canny_l1
    monkeypatch.setitem(sys.modules, "drake_prosthesis.metrics.epsilon", mod)
    return calls


def test_epsilon_uses_pads_above_threshold_relative_to_center(fake_quality):
    pos = np.arange(54, dtype=float).reshape(18, 3)
    nrm = np.tile([0.0, 0.0, 2.0], (18, 1))
    f = np.zeros(18)
    f[[0, 2, 5]] = [3.0, 1.5, 0.9]
    eps = final_force_epsilon(f, pos, nrm, mu=0.5, center=np.array([1.0, 1.0, 1.0]))
    assert eps == 2.0  # pads 0 and 2 (> 1 N)
    pts, nr, mu = fake_quality[-1]
    assert np.allclose(pts, pos[[0, 2]] - 1.0)
    assert np.allclose(nr, [[0, 0, 1], [0, 0, 1]]) and mu == 0.5
    # fewer than two contacts: no grasp
    assert final_force_epsilon(np.eye(18)[0] * 5, pos, nrm, 0.5) == 0.0
    with pytest.raises(UserError, match="NaN"):
        final_force_epsilon(np.full(18, np.nan), pos, nrm, 0.5)


def test_compare_epsilon_pairs_on_same_pose(fake_quality):
    pos = np.random.default_rng(0).normal(size=(18, 3))
    nrm = np.tile([0.0, 0.0, 1.0], (18, 1))
    gen = np.zeros((3, 18))
    demo = np.zeros((3, 18))
    gen[:, :3] = 2.0
    demo[:, :4] = 2.0
    frames = lambda i: None if i == 2 else (pos, nrm, None, 0.6)  # noqa: E731
    res = compare_epsilon(gen, demo, ["a", "b", "a"], frames)
    assert res.n_grasps == 2
    assert res.generated_mean == 3.0 and res.demonstrated_mean == 4.0
    assert res.per_type_generated == {"a": 3.0, "b": 3.0}


def test_epsilon_with_project_grasp_quality():
    from drake_prosthesis.metrics import epsilon as grasp_quality  # noqa: F401  (the function compare_epsilon uses)

    # Two antipodal pads pressing on a 4 cm object plus a third from below: force closure.
    pos = np.zeros((18, 3))
    nrm = np.tile([1.0, 0.0, 0.0], (18, 1))
    pos[0], nrm[0] = [-0.02, 0, 0], [1, 0, 0]
    pos[2], nrm[2] = [0.02, 0, 0], [-1, 0, 0]
    pos[5], nrm[5] = [0, 0, -0.02], [0, 0, 1]
    pos[8], nrm[8] = [0, 0, 0.02], [0, 0, -1]
    f = np.zeros(18)
    f[[0, 2, 5, 8]] = 5.0
    eps = final_force_epsilon(f, pos, nrm, mu=0.8, center=np.zeros(3))
    assert eps > 0.0
    f_weak = f.copy()
    f_weak[[5, 8]] = 0.5  # only the antipodal pair stays in contact
    assert final_force_epsilon(f_weak, pos, nrm, mu=0.8, center=np.zeros(3)) <= eps


# -- command -------------------------------------------------------------------------------------


def _toy_study():
    x, y = make_sequences(n_per_type=8, n_time=16)
    times = [np.linspace(0.0, 0.8, 16)] * len(x)
    return force_pipeline.ForceStudy(forces=list(x), times=times, grasp_types=list(y),
                                     description={"synthetic": True, "seed": 0})


def test_train_force_command_writes_models_metrics_and_resumes(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(force_pipeline, "load_force_study", lambda path, seed: _toy_study())
    out = tmp_path / "force"
    args = build_parser().parse_args(["train", "force", "--epochs", "2", "--out", str(out),
                                 "--n-time", "12", "--threads", "1"])
    assert args.func(args) == 0
    for name in ("metrics.json", "analysis.json", "temporal_model.npz", "dynamic_model.pt",
                 "dynamic_checkpoint.pt", "contact_patterns.txt",
                 "figures/reproduction_error.png", "figures/temporal_gmr.png",
                 "figures/static_trajectories.png", "figures/dynamic_trajectories.png"):
        assert (out / name).exists(), name
    m = json.loads((out / "metrics.json").read_text())
    assert m["data"]["source"] == "synthetic"
    assert m["static"]["n_synergies_90pct"]["thesis"] == 8
    assert m["reproduction"]["static_error_percent"]["thesis"] == 0.98
    assert m["reproduction"]["dynamic_test_error_n"]["ours_synthetic"] > 0
    assert "synthetic" in m["note"]
    # a second run with more epochs continues from the checkpoint of the first
    args = build_parser().parse_args(["train", "force", "--epochs", "2", "--out", str(out),
                                 "--n-time", "12", "--no-figures", "--threads", "1"])
    assert args.func(args) == 0
    assert "resumed from epoch 4" in capsys.readouterr().out


def test_load_study_from_saved_handover_file_and_folder(tmp_path):
    datasets = pytest.importorskip("drake_prosthesis.datasets")
    data = datasets.generate_handover_study(seed=3, n_grasps=16)
    path = datasets.save(data, tmp_path / "study")
    study = force_pipeline.load_force_study(str(path), seed=0)
    assert len(study.forces) == 16 and study.synthetic
    assert all(f.shape[1] == 18 for f in study.forces)
    assert len(force_pipeline.load_force_study(str(tmp_path), seed=0).forces) == 16
    pos, nrm, center, mu, on = study.frames(0)  # contacts of the hand closed onto the object
    assert pos.shape == nrm.shape == (18, 3) and center.shape == (3,) and mu > 0
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0)
    assert on.shape == (18,) and 2 <= on.sum() <= 18  # pads on the object carry the force
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(UserError, match="no handover force data"):
        force_pipeline.load_force_study(str(empty), seed=0)


def test_train_force_bad_input(tmp_path):
    args = build_parser().parse_args(["train", "force", "--epochs", "-1"])
    with pytest.raises(UserError, match="--epochs"):
        args.func(args)
    args = build_parser().parse_args(["train", "force", "--data", str(tmp_path / "missing")])
    with pytest.raises(UserError, match="no such file"):
        args.func(args)
