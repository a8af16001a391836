"""The package finds its models, scenario files and shipped data when installed from a wheel,
not only in a checkout (they are package data, located through ``drake_prosthesis.resources``)."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from drake_prosthesis import resources
from drake_prosthesis.errors import UserError

ROOT = Path(__file__).resolve().parents[1]


def test_bundled_files_resolve_by_name_and_unknown_names_list_them():
    assert resources.resolve_file("sac_tomato_soup_can") == resources.diagrams_dir() / "sac_tomato_soup_can.yaml"
    assert resources.resolve_file("default_study", "study").parent.name == "studies"
    with pytest.raises(UserError, match="bundled scenarios: .*scripted_grasp"):
        resources.resolve_file("no_such_scenario")


def test_an_installed_wheel_finds_its_models_scenarios_and_data(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                    "-w", str(dist), str(ROOT)], check=True, capture_output=True)
    wheel = next(dist.glob("drake_prosthesis-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    for must in ("drake_prosthesis/models/package.xml", "drake_prosthesis/models/prosthesis/kit_hand_female.sdf",
                 "drake_prosthesis/models/objects/tomato_soup_can.sdf", "drake_prosthesis/diagrams/default.yaml",
                 "drake_prosthesis/diagrams/studies/default_study.yaml",
                 "drake_prosthesis/data/recognizer/palm_cnn.pt"):
        assert must in names, must
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
                   check=True, capture_output=True)
    probe = ("import drake_prosthesis.resources as r; "
             "assert r.__file__.startswith(%r), r.__file__; "
             "assert (r.models_dir() / 'package.xml').is_file(); "
             "assert (r.models_dir() / 'objects' / 'apple.sdf').is_file(); "
             "assert r.resolve_file('scripted_grasp').is_file(); "
             "assert r.resolve_file('thesis_study', 'study').is_file(); "
             "assert (r.data_dir() / 'grasp_database').is_dir(); print('ok')") % str(site)
    env = dict(os.environ, PYTHONPATH=str(site))
    out = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
