"""The study's episode function: one planned episode -> the closed-loop episode's metrics.

:func:`run_study_episode` translates a study episode spec (see
:func:`drake_prosthesis.study.spec.plan_episodes`) into a
:class:`drake_prosthesis.simulation.episode.EpisodeSpec`, runs it and keeps the metrics the analysis needs
plus each trial's details. All subjects are synthetic virtual subjects.

The closed-loop episode draws subject ``index`` of ``seed`` from the population with the study's
``subjects.distribution`` overrides, the same subject the study plan lists.
"""

from __future__ import annotations

from drake_prosthesis.errors import UserError

METRIC_KEYS = ("success", "score", "attempts", "grasp_time_s", "emg_commands",
               "integrated_emg_mVs", "sim_time_s", "wall_time_s")
"""What every episode function returns (the analysis reads these)."""

_EPISODE_OPTIONS = ("distance_threshold_m", "csc_forearm_roll_deg", "top_wrist_gain", "side_wrist_gain",
                    "hold_duration", "lift_height", "rotate_angle_deg", "clearance", "grasp_height")


def to_episode_spec(spec: dict) -> dict:
    """The :class:`drake_prosthesis.simulation.episode.EpisodeSpec` fields (a dict) of a study episode."""
    options = {"max_attempts": int(spec["max_attempts"]),
               "attempt_timeout_s": float(spec["timeout_s"]),
               "recognizer_accuracy": float(spec["recognizer_accuracy"])}
    for key, value in spec.get("options", {}).items():
        if key not in _EPISODE_OPTIONS:
            raise UserError(f"episode_options.{key}: not an episode option; known: {', '.join(_EPISODE_OPTIONS)}")
        options[key] = value
    if spec.get("subject_distribution"):
        options["subject_distribution"] = {k: [float(x) for x in v]
                                           for k, v in spec["subject_distribution"].items()}
    return {
        "scheme": spec["scheme"],
        "object": spec["object"],
        "approach": spec["approach"],
        "subject": "sampled",
        "subject_seed": int(spec["subject_seed"]),
        "subject_index": int(spec["subject"]),
        "seed": int(spec["seed"]),
        "contact_mode": spec["contact_mode"],
        "time_step": spec.get("time_step"),
        "options": options,
    }


def run_study_episode(spec: dict) -> dict:
    """Run one study episode in the closed-loop simulation; returns its metrics (JSON-able).

    Keys: ``METRIC_KEYS`` (grasp time from the start to the lift, of the successful trial;
    None if both trials failed) and ``trials`` (per-trial details without the logs).
    """
    from drake_prosthesis.simulation.episode import run_episode

    report = run_episode(to_episode_spec(spec))
    out = {k: report.get(k) for k in METRIC_KEYS}
    out["emg_commands_successful_attempt"] = report.get("emg_commands_successful_attempt")
    out["trials"] = [{k: v for k, v in t.items() if k != "user_actions_s"} for t in report.get("trials", [])]
    return out


def validate_study_episode(spec: dict) -> None:
    """Check one planned study episode as the episode itself would (option keys and ranges),
    before anything runs; raises UserError naming the episode and the key."""
    from drake_prosthesis.simulation.episode import EpisodeSpec

    try:
        EpisodeSpec(**to_episode_spec(spec)).to_scenario()
    except UserError as err:
        raise UserError(f"episode {spec.get('episode_id', '?')}: {err}") from None


# The runner checks every planned episode with this before starting workers (fail fast).
run_study_episode.validate_episode_spec = validate_study_episode
