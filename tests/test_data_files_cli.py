"""24 broken data files, as a user could produce them: each `data describe` and `train postural`
ends in a one-line error naming the problem and exit code 2, never a traceback."""

from __future__ import annotations

import json

import numpy as np
import pytest

from drake_prosthesis.cli import main
from drake_prosthesis.datasets import generate_static_study, save


def _arrays(npz):
    with np.load(npz) as z:
        return {k: z[k] for k in z.files}


def _sidecar(base, **changes):
    meta = json.loads(base.with_suffix(".json").read_text())
    meta.update(changes)
    base.with_suffix(".json").write_text(json.dumps(meta))


def _drop_sidecar_key(key):
    def f(base):
        meta = json.loads(base.with_suffix(".json").read_text())
        del meta[key]
        base.with_suffix(".json").write_text(json.dumps(meta))
    return f


def _rewrite_arrays(change):
    def f(base):
        arrays = _arrays(base.with_suffix(".npz"))
        change(arrays)
        np.savez(base.with_suffix(".npz"), **arrays)
        _sidecar(base, npz_sha256=None)  # as a user's own edited file: no hash to check
        meta = json.loads(base.with_suffix(".json").read_text())
        meta.pop("npz_sha256")
        base.with_suffix(".json").write_text(json.dumps(meta))
    return f


def _set(key, value):
    def change(a):
        a[key] = value(a) if callable(value) else value
    return change


def _remove(key):
    def change(a):
        del a[key]
    return change


def _nan(a):
    a["postures"] = a["postures"].copy()
    a["postures"][3, 2] = np.nan


CASES = {
    "npz missing": lambda b: b.with_suffix(".npz").unlink(),
    "npz is a folder": lambda b: (b.with_suffix(".npz").unlink(), b.with_suffix(".npz").mkdir()),
    "npz random bytes": lambda b: b.with_suffix(".npz").write_bytes(np.random.default_rng(0).bytes(4000)),
    "npz truncated": lambda b: b.with_suffix(".npz").write_bytes(b.with_suffix(".npz").read_bytes()[:1500]),
    "npz empty": lambda b: b.with_suffix(".npz").write_bytes(b""),
    "sidecar missing": lambda b: b.with_suffix(".json").unlink(),
    "sidecar not JSON": lambda b: b.with_suffix(".json").write_text("{count: 3"),
    "sidecar binary": lambda b: b.with_suffix(".json").write_bytes(bytes(range(256))),
    "sidecar a list": lambda b: b.with_suffix(".json").write_text("[1, 2, 3]"),
    "sidecar null": lambda b: b.with_suffix(".json").write_text("null"),
    "format_version a string": lambda b: _sidecar(b, format_version="2"),
    "format_version from the future": lambda b: _sidecar(b, format_version=99),
    "format of another tool": lambda b: _sidecar(b, format="something.else"),
    "kind unknown": lambda b: _sidecar(b, kind="video"),
    "joint_names a number": lambda b: _sidecar(b, joint_names=16),
    "joint_names one short": lambda b: _sidecar(b, joint_names=json.loads(b.with_suffix(".json").read_text())["joint_names"][:-1]),
    "units a list": lambda b: _sidecar(b, units=["rad"]),
    "postures in degrees by unit": lambda b: _sidecar(b, units={"postures": "deg", "hand_length_m": "m", "object_diameter_m": "m"}),
    "hash does not match": lambda b: _sidecar(b, npz_sha256="0" * 64),
    "NaN in postures": _rewrite_arrays(_nan),
    "no samples": _rewrite_arrays(lambda a: a.update({k: v[:0] for k, v in a.items()})),
    "fractional subject ids": _rewrite_arrays(_set("subject", lambda a: a["subject"] + 0.5)),
    "postures one-dimensional": _rewrite_arrays(_set("postures", lambda a: a["postures"][:, 0])),
    "grasp_type array missing": _rewrite_arrays(_remove("grasp_type")),
}


@pytest.fixture(scope="module")
def small():
    return generate_static_study(seed=3, n_subjects=2, n_repetitions=1)


@pytest.mark.parametrize("case", list(CASES))
def test_broken_data_file_is_a_one_line_error(case, small, tmp_path, capsys):
    assert len(CASES) == 24
    base = tmp_path / "static"
    save(small, base)
    CASES[case](base)
    for argv in (["data", "describe", str(base.with_suffix(".npz")), "--no-plot"],
                 ["train", "postural", "--data", str(base.with_suffix(".npz")), "--epochs", "1",
                  "--folds", "2", "--out", str(tmp_path / "model")]):
        capsys.readouterr()
        rc = main(argv)
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2, (case, argv[:2], err)
        assert len(err) == 1 and "Traceback" not in err[0], (case, err)
