"""Virtual study subjects: hand size and personal grasping style.

Variation is structured the way it is in a real study: a subject has a hand length, a glove
calibration error, a grasping style (finger spread, thumb abduction, soft-tissue compliance,
how far idle fingers curl, DIP-PIP coupling), a movement speed and a grip-force habit; each
trial varies around that subject's own values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_prosthesis.datasets.grasp_synthesis import GraspStyle


@dataclass(frozen=True)
class Subject:
    """One virtual subject (all lengths m, angles rad)."""

    index: int
    hand_length_m: float
    spread_gain: float
    thumb_abd_offset_rad: float
    compliance_m: float
    others_offset: float
    dip_ratio: float
    speed: float            # > 1 moves faster than average
    force_gain: float       # grip-force safety margin habit
    glove_gain: np.ndarray  # (16,) residual calibration gain error
    glove_offset_rad: np.ndarray  # (16,) residual calibration offset
    seed: int


def sample_subjects(seed: int, n: int, hand_length_mean_m: float, hand_length_sd_m: float
                    ) -> list[Subject]:
    """Draw ``n`` subjects whose hand lengths have exactly the given mean and SD.

    The sample is standardised so that the study's reported statistics (e.g. thesis 3.1.2:
    180.2 +/- 16.9 mm) hold for the generated cohort, not just in expectation.
    """
    ss = np.random.SeedSequence([seed, 7])
    rngs = [np.random.default_rng(s) for s in ss.spawn(n)]
    z = np.array([r.standard_normal() for r in rngs])
    if n > 1:
        z = (z - z.mean()) / z.std(ddof=1)
    lengths = np.clip(hand_length_mean_m + hand_length_sd_m * z, 0.13, 0.25)
    out = []
    for i, r in enumerate(rngs):
        out.append(Subject(
            index=i, hand_length_m=float(lengths[i]),
            spread_gain=float(np.clip(r.normal(1.0, 0.25), 0.4, 1.7)),
            thumb_abd_offset_rad=float(r.normal(0.0, 0.1)),
            compliance_m=float(r.uniform(0.001, 0.0035)),
            others_offset=float(r.normal(0.0, 0.1)),
            dip_ratio=float(np.clip(r.normal(0.75, 0.1), 0.45, 1.0)),
            speed=float(np.clip(r.lognormal(0.0, 0.18), 0.6, 1.6)),
            force_gain=float(np.clip(r.lognormal(0.0, 0.25), 0.5, 2.2)),
            glove_gain=np.clip(r.normal(1.0, 0.04, 16), 0.85, 1.15),
            glove_offset_rad=r.normal(0.0, np.deg2rad(2.0), 16),
            seed=int(r.integers(2**31)),
        ))
    return out


def trial_style(subject: Subject, rng: np.random.Generator) -> GraspStyle:
    """A trial's grasp style: the subject's style plus trial-to-trial variation."""
    L = subject.hand_length_m
    return GraspStyle(
        spread_gain=max(0.2, subject.spread_gain + rng.normal(0.0, 0.1)),
        thumb_abd_offset_rad=subject.thumb_abd_offset_rad + rng.normal(0.0, 0.05),
        compliance_m=float(np.clip(subject.compliance_m + rng.normal(0.0, 0.0004), 0.0, 0.005)),
        others_offset=subject.others_offset + rng.normal(0.0, 0.05),
        dip_ratio=float(np.clip(subject.dip_ratio + rng.normal(0.0, 0.03), 0.4, 1.0)),
        offset_m=rng.normal(0.0, 0.012 * L, 3) * np.array([1.0, 1.0, 0.3]),
        tilt_rad=float(rng.normal(0.0, np.deg2rad(5.0))),
    )
