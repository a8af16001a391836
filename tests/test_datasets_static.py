import json

import numpy as np
import pytest

from drake_prosthesis.datasets import (
    GLOVE_JOINTS_16, DataFormatError, generate_static_study, load, save,
)
from drake_prosthesis.datasets.static_study import GLOVE_LOWER_16, GLOVE_UPPER_16


@pytest.fixture(scope="module")
def small():
    return generate_static_study(seed=3, n_subjects=2, n_repetitions=1)


def test_shapes_labels_and_metadata(small):
    n = 2 * 5 * 10
    assert small.postures.shape == (n, 16)
    assert set(small.grasp_type) == {"cylindrical", "spherical", "disk", "pinch", "lateral"}
    assert small.metadata["synthetic"] is True
    assert small.metadata["joint_names"] == GLOVE_JOINTS_16
    assert np.all(np.isfinite(small.postures))


def test_deterministic_by_seed(small):
    again = generate_static_study(seed=3, n_subjects=2, n_repetitions=1)
    other = generate_static_study(seed=4, n_subjects=2, n_repetitions=1)
    np.testing.assert_array_equal(small.postures, again.postures)
    assert not np.allclose(small.postures, other.postures)


def test_within_calibrated_joint_ranges(small):
    assert np.all(small.postures >= GLOVE_LOWER_16 - 1e-12)
    assert np.all(small.postures <= GLOVE_UPPER_16 + 1e-12)


def test_hand_length_statistics_follow_thesis():
    d = generate_static_study(seed=0, n_subjects=15, n_repetitions=1, objects_per_type=1)
    per_subject = np.array([d.hand_length_m[d.subject == s][0] for s in range(15)])
    assert per_subject.mean() == pytest.approx(0.1802, abs=1e-4)
    assert per_subject.std(ddof=1) == pytest.approx(0.0169, abs=1e-4)


@pytest.mark.parametrize("gt", ["cylindrical", "spherical", "disk"])
def test_flexion_falls_with_diameter(small, gt):
    m = small.grasp_type == gt
    flex = small.postures[m][:, [4, 5, 6, 7]].sum(axis=1)  # index/middle MCP + PIP
    r = np.corrcoef(small.object_diameter_m[m], flex)[0, 1]
    assert r < -0.6


def test_roundtrip(tmp_path, small):
    p = save(small, tmp_path / "static")
    assert p.suffix == ".npz" and (tmp_path / "static.json").exists()
    back = load(tmp_path / "static.json")
    np.testing.assert_array_equal(back.postures, small.postures)
    assert list(back.object_name) == list(small.object_name)
    assert back.metadata["synthetic"] is True and back.metadata["seed"] == 3


def test_rejects_nan(tmp_path, small):
    small_bad = generate_static_study(seed=3, n_subjects=1, n_repetitions=1, objects_per_type=1)
    small_bad.postures[2, 5] = np.nan
    with pytest.raises(DataFormatError, match="NaN"):
        save(small_bad, tmp_path / "bad")


def _rewrite_sidecar(tmp_path, small, **changes):
    save(small, tmp_path / "s")
    meta = json.loads((tmp_path / "s.json").read_text())
    meta.update(changes)
    (tmp_path / "s.json").write_text(json.dumps(meta))
    return tmp_path / "s.npz"


def test_rejects_missing_joint(tmp_path, small):
    p = _rewrite_sidecar(tmp_path, small, joint_names=GLOVE_JOINTS_16[:-1])
    with pytest.raises(DataFormatError, match="PalmArch"):
        load(p)


def test_rejects_wrong_units(tmp_path, small):
    p = _rewrite_sidecar(tmp_path, small, units={"postures": "deg"})
    with pytest.raises(DataFormatError, match="unit of 'postures'"):
        load(p)


def test_rejects_degrees_values_and_changed_file(tmp_path, small):
    d = generate_static_study(seed=3, n_subjects=1, n_repetitions=1, objects_per_type=1)
    d.postures = np.rad2deg(d.postures)
    with pytest.raises(DataFormatError, match="degrees"):
        save(d, tmp_path / "deg")
    save(small, tmp_path / "s")
    (tmp_path / "s.npz").write_bytes((tmp_path / "s.npz").read_bytes()[:-10])
    with pytest.raises(DataFormatError, match="sha256"):
        load(tmp_path / "s.npz")


def test_missing_sidecar(tmp_path, small):
    save(small, tmp_path / "s")
    (tmp_path / "s.json").unlink()
    with pytest.raises(DataFormatError, match="sidecar"):
        load(tmp_path / "s.npz")


@pytest.mark.parametrize("sidecar,message", [
    ("[1, 2, 3]", "must be a JSON object"),
    ("null", "must be a JSON object"),
    ('{"format": "drake_prosthesis.demonstrations", "format_version": "2"}', "format_version' must be an integer"),
])
def test_malformed_sidecar_is_a_one_line_error(tmp_path, small, sidecar, message):
    save(small, tmp_path / "s")
    (tmp_path / "s.json").write_text(sidecar)
    with pytest.raises(DataFormatError, match=message):
        load(tmp_path / "s.npz")


@pytest.mark.parametrize("changes,message", [
    ({"joint_names": 16}, "'joint_names' must be a list of names"),
    ({"units": ["rad"]}, "'units' must map array names"),
])
def test_sidecar_fields_of_the_wrong_type_name_the_field(tmp_path, small, changes, message):
    with pytest.raises(DataFormatError, match=message):
        load(_rewrite_sidecar(tmp_path, small, **changes))


def test_a_file_without_postures_and_fractional_subject_ids_are_refused(tmp_path, small):
    import dataclasses

    empty = dataclasses.replace(small, postures=small.postures[:0], grasp_type=small.grasp_type[:0],
                                object_name=small.object_name[:0], object_diameter_m=small.object_diameter_m[:0],
                                hand_length_m=small.hand_length_m[:0], subject=small.subject[:0],
                                repetition=small.repetition[:0])
    try:
        save(empty, tmp_path / "empty")
    except DataFormatError:
        pass  # refusing to write it is as good
    else:
        with pytest.raises(DataFormatError, match="holds no postures"):
            load(tmp_path / "empty.npz")
    save(small, tmp_path / "frac")  # then a user's own file with fractional ids
    with np.load(tmp_path / "frac.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays["subject"] = arrays["subject"].astype(float) + 0.5
    np.savez(tmp_path / "frac.npz", **arrays)
    with pytest.raises(DataFormatError, match="integer subject ids"):
        load(tmp_path / "frac.npz", verify_hash=False)


def test_train_postural_takes_the_folder_data_generate_writes(tmp_path, small, capsys):
    from drake_prosthesis.cli import main

    save(small, tmp_path / "static")
    assert main(["train", "postural", "--data", str(tmp_path), "--epochs", "1", "--folds", "2",
                 "--out", str(tmp_path / "out")]) == 0
    assert main(["train", "postural", "--data", str(tmp_path / "out"), "--out", str(tmp_path / "o2")]) == 2
    assert "no 'static' data file" in capsys.readouterr().err
