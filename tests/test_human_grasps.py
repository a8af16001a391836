"""Thesis 3.1.4's evaluation on the simulated human hand: generated grasps, resumable."""

import json

from drake_prosthesis.cli import main
from drake_prosthesis.study.human_grasps import HumanGraspConfig, run_human_evaluation

OBJECTS = ["apple", "tomato_soup_can", "spoon"]


def test_resumed_human_grasp_evaluation_equals_an_uninterrupted_one(tmp_path):
    cfg = HumanGraspConfig(n_perturbations=1)
    whole = run_human_evaluation(tmp_path / "whole", config=cfg, objects=OBJECTS,
                                 grasp_types=["spherical", "cylindrical"], progress=False)
    part = tmp_path / "part"
    run_human_evaluation(part, config=cfg, objects=OBJECTS, grasp_types=["spherical", "cylindrical"], progress=False)
    lines = (part / "grasps.jsonl").read_text().splitlines()
    (part / "grasps.jsonl").write_text("\n".join(lines[:1]) + "\n" + lines[1][:40])  # killed mid-line
    resumed = run_human_evaluation(part, config=cfg, objects=OBJECTS, grasp_types=["spherical", "cylindrical"],
                                   progress=False)
    assert resumed["per_type"] == whole["per_type"]
    rows = [json.loads(x) for x in (part / "grasps.jsonl").read_text().splitlines()]
    assert len(rows) == 3  # apple (sphere), soup can and spoon (cylinder)
    apple = [r for r in rows if r["model"] == "apple"][0]
    assert apple["error"] is None and apple["epsilon"] > 0 and apple["robust_epsilon"] >= 0
    spoon = [r for r in rows if r["model"] == "spoon"][0]
    assert spoon["error"] is None or "overlaps the object" in spoon["error"]  # a cause, not a crash
    assert (part / "human_epsilon.png").is_file() and (part / "human_epsilon.md").is_file()


def test_cli_human_grasps_refuses_a_folder_of_another_configuration(tmp_path, capsys):
    out = str(tmp_path / "h")
    assert main(["evaluate", "human-grasps", "--objects", "apple", "--types", "spherical", "--perturbations", "0",
                 "--out", out, "--quiet"]) == 0
    assert "spherical" in capsys.readouterr().out
    assert main(["evaluate", "human-grasps", "--objects", "apple", "--types", "spherical", "--perturbations", "1",
                 "--out", out, "--quiet"]) == 2
    assert "different evaluation" in capsys.readouterr().err
