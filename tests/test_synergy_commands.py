"""The ``train postural`` / ``train kinematic`` commands on tiny synthetic studies."""

import json

import pytest
import torch

from drake_prosthesis import cli

torch.set_num_threads(1)


def test_train_postural_writes_model_figures_and_metrics(tmp_path):
    out = tmp_path / "post"
    rc = cli.main(["train", "postural", "--n-subjects", "1", "--epochs", "5", "--folds", "0",
                   "--out", str(out)])
    assert rc == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["trained_on"] == "synthetic data"
    assert set(metrics["reproduction_error_deg"]) == {"PCA-2", "AE-2", "AE-2 + size",
                                                      "AE-3 + size"}
    assert metrics["cluster_structure"]["pinch_cylindrical"]["thesis"] == 0.5
    for f in ("reproduction_error.png", "synergy_clusters.png", "generated_grasps.json",
              "model/metadata.json", "model/weights.npz"):
        assert (out / f).is_file(), f
    grasps = json.loads((out / "generated_grasps.json").read_text())["grasps"]
    assert {g["grasp_type"] for g in grasps} == {"cylindrical", "spherical", "disk", "pinch"}
    assert all(0.0 <= g["finger_motor"] <= 1.0 for g in grasps)


def test_train_rejects_bad_options(tmp_path, capsys):
    assert cli.main(["train", "postural", "--folds", "1", "--out", str(tmp_path)]) == 2
    assert "--folds" in capsys.readouterr().err
    assert cli.main(["train", "kinematic", "--data", str(tmp_path / "nope"),
                     "--out", str(tmp_path)]) == 2
    assert "no such file" in capsys.readouterr().err


def test_train_group_lists_subcommands(capsys):
    with pytest.raises(SystemExit):
        cli.main(["train", "--help"])
    text = capsys.readouterr().out
    assert "postural" in text and "kinematic" in text


def test_train_kinematic_on_a_small_study(tmp_path):
    from drake_prosthesis.datasets import generate_kinematic_study, save

    data = generate_kinematic_study(seed=1, n_subjects=1, n_repetitions=2, pairs_per_subject=8)
    save(data, tmp_path / "kin")
    out = tmp_path / "out"
    assert cli.main(["train", "kinematic", "--data", str(tmp_path / "kin"), "--out",
                     str(out), "--n-basis", "8"]) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["kinematic_synergies"]["n_for_80pct"]["thesis"] == 6
    assert len(m["kinematic_synergies"]["reproduction_error_pct_per_joint"]) == 22
    prim = m["synergy_primitives"]["reproduction_error_pct"]
    assert prim["primitive"]["ours"] >= prim["synergy"]["ours"] - 1e-9
    for f in ("explained_variance.png", "reproduction_error_per_joint.png",
              "synergy_trajectories.png", "model/kinematic_model.npz"):
        assert (out / f).is_file(), f
