"""Broken scenario files end in a one-line error naming the key, never a traceback or a run that
does not end (issue: nothing crashes, hangs or leaks)."""

import pytest

from drake_prosthesis import cli
from drake_prosthesis.errors import UserError
from drake_prosthesis.simulation.scenario import load_scenario

BROKEN = [
    ("forearm: {lift_height: .nan}", "forearm.lift_height"),
    ("forearm: {lift_height: -0.1}", "forearm.lift_height"),
    ("object: {x: .inf}", "object.x"),
    ("object: {x: 100}", "object.x"),
    ("object: {y: -3.0}", "object.y"),
    ("object: {yaw_deg: .nan}", "object.yaw_deg"),
    ("episode: {attempt_timeout_s: .inf}", "episode.attempt_timeout_s"),
    ("episode: {attempt_timeout_s: 1e6}", "episode.attempt_timeout_s"),
    ("episode: {subject_index: 100000000}", "episode.subject_index"),
    ("episode: {max_attempts: 1000}", "episode.max_attempts"),
    ("episode: {top_wrist_gain: 1e9}", "episode.top_wrist_gain"),
    ("hand: {wrist_angle_deg: .nan}", "hand.wrist_angle_deg"),
    ("hand: {wrist_angle_deg: 400}", "hand.wrist_angle_deg"),
    ("duration: .inf", "duration"),
    ("duration: 1e9", "duration"),
    ("time_step: 1e-9", "time_step"),
    ("outputs: {log_rate: 1e9}", "outputs.log_rate"),
    ("outputs: {quality_rate: .nan}", "outputs.quality_rate"),
    ("forearm: {hold_duration: 1e7}", "forearm.hold_duration"),
    ("forearm: {rotate_angle_deg: 1e4}", "forearm.rotate_angle_deg"),
    ("forearm: {grasp_height: 0.5}", "forearm.grasp_height"),
    ("forearm: {standoff: .inf}", "forearm.standoff"),
    ("seed: -1", "seed"),
    ("seed: 1\nseed: 2", "duplicate key 'seed'"),
    ("object: {name: apple, name: tomato_soup_can}", "duplicate key 'name'"),
    ("episode: {subject: sampled, subject_distribution: {bogus: [1, 2]}}", "episode.subject_distribution.bogus"),
    ("episode: {subject: sampled, subject_distribution: {reaction_time_s: [-1, 0.2]}}",
     "episode.subject_distribution.reaction_time_s"),
    ("forearm: {reach_duration: -1}", "forearm.reach_duration"),
    ("forearm: {close_duration: .inf}", "forearm.close_duration"),
    ("forearm: {lift_duration: 1e12}", "forearm.lift_duration"),
    ("forearm: {rotate_duration: .nan}", "forearm.rotate_duration"),
    ("forearm: {hold_after_rotate: -3}", "forearm.hold_after_rotate"),
    ("forearm: {start_delay: 1e5}", "forearm.start_delay"),
    ("forearm: {clearance: 2.0}", "forearm.clearance"),
    ("forearm: {hand_yaw_deg: .inf}", "forearm.hand_yaw_deg"),
    ("forearm: {approach: sideways}", "forearm.approach"),
    ("hand: {effort_limit: .nan}", "hand.effort_limit"),
    ("hand: {effort_limit: 5}", "hand.effort_limit"),
    ("hand: {thumb_closure: -0.5}", "hand.thumb_closure"),
    ("hand: {finger_closure: 1e3}", "hand.finger_closure"),
    ("hand_size: giant", "hand_size"),
    ("contact_mode: hydroelastic", "contact_mode"),
    ("object: {name: teapot}", "object.name"),
    ("object: {nmae: apple}", "nmae"),
    ("object: [1, 2, 3]", "object"),
    ("forearm: 7", "forearm"),
    ("time_step: fast", "time_step"),
    ("episode: {scheme: magic}", "episode.scheme"),
    ("episode: {recognizer_accuracy: 1.5}", "episode.recognizer_accuracy"),
    ("episode: {distance_threshold_m: 5.0}", "episode.distance_threshold_m"),
]


@pytest.mark.parametrize("text,key", BROKEN, ids=[k for _, k in BROKEN])
def test_broken_value_is_an_error_naming_the_key(text, key):
    with pytest.raises(UserError, match=key.replace(".", r"\.")):
        load_scenario(data=text)


@pytest.mark.parametrize("text,key", BROKEN, ids=[k for _, k in BROKEN])
def test_broken_scenario_file_exits_2_with_one_line(text, key, tmp_path, capsys):
    """Through the command line, as a user meets it: exit code 2, one line, nothing written."""
    path = tmp_path / "broken.yaml"
    path.write_text(text + "\n")
    assert cli.main(["simulate", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0], err
    assert not (tmp_path / "out").exists()


def test_subject_distribution_can_be_used_in_a_scenario():
    s = load_scenario(data="episode: {subject: sampled, subject_distribution: {reaction_time_s: [0.5, 0.2]}}")
    assert s.episode.subject_distribution == {"reaction_time_s": [0.5, 0.2]}


def test_yaml_1_2_exponent_floats_are_numbers():
    assert load_scenario(data="time_step: 1e-3").time_step == pytest.approx(0.001)


@pytest.mark.parametrize("content", [b"\xff\xfe\x00garbage\x81", None])
def test_unreadable_scenario_file_is_a_one_line_error(tmp_path, capsys, content):
    path = tmp_path / "scenario.yaml"
    if content is None:
        path.mkdir()  # a folder where a file is expected
    else:
        path.write_bytes(content)
    assert cli.main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0]


def test_out_under_a_regular_file_fails_before_the_run(tmp_path, capsys):
    blocker = tmp_path / "report"
    blocker.write_text("not a folder")
    assert cli.main(["simulate", "--out", str(blocker / "sub")]) == 2
    assert "is a file" in capsys.readouterr().err
