"""Step convergence of simulated outcomes (docs/physics.md).

A simulated outcome counts only when it is converged: the same success and score at half the
step, object slip, grasp force and epsilon within stated tolerances of the finest step.
:func:`outcome_at_step` runs one scenario at one plant step and returns the numbers the criteria
compare; :func:`convergence_failures` checks a set of them against :data:`TOLERANCES`.
``benchmarks/convergence.py`` prints the table (step x outcome x cost); ``tests/test_physics.py``
asserts the criteria.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

import numpy as np

from drake_prosthesis.simulation.scenario import Scenario


@dataclass(frozen=True)
class Tolerances:
    """How far an outcome may move from the finest step's and still count as the same."""

    slip_m: float = 0.0015
    """Object slip in the hand (lifting, rotating), absolute, m: 30 % of the assessment's 5 mm."""
    slip_deg: float = 2.0
    """Object rotation in the hand (lifting, rotating), absolute, degrees: 40 % of its 5 deg."""
    grasp_force_rel: float = 0.15
    """Mean total contact force while holding, relative."""
    epsilon_rel: float = 0.25
    """Mean Ferrari-Canny epsilon while holding, relative."""


TOLERANCES = Tolerances()


def outcome_at_step(scenario: Scenario, time_step: float, first_attempt_only: bool = True,
                    contact_mode: str | None = None) -> dict:
    """Run ``scenario`` with plant step ``time_step`` (s) (and ``contact_mode`` if given);
    returns its outcome summary.

    Keys: ``time_step``, ``success``, ``score``, ``slip_lifting_m/deg``, ``slip_rotating_m/deg``,
    ``grasp_force_N`` and ``epsilon`` (scripted grasps only: mean over the hold after lifting),
    ``wall_s``, ``real_time_factor``. Episodes run one attempt when ``first_attempt_only`` (a
    second attempt would hide a first that failed).
    """
    sc = copy.deepcopy(scenario)
    sc.time_step = float(time_step)
    if contact_mode is not None:
        sc.contact_mode = contact_mode
    sc.outputs.plots = False
    wall0 = time.perf_counter()
    if sc.episode is not None:
        from drake_prosthesis.simulation.episode import run_attempt

        if first_attempt_only:
            sc.episode.max_attempts = 1
        out, _ = run_attempt(sc, 0)
        a = out["assessment"]
        res = dict(success=bool(out["success"]), score=int(out["score"]), grasp_force_N=None, epsilon=None,
                   real_time_factor=out["real_time_factor"])
    else:
        from drake_prosthesis.simulation.run import run_scenario

        run = run_scenario(sc, progress=False)
        r = run.report
        a = r["assessment"]
        phases = run.phases
        f = run.signals["forces"]
        ft = f.sample_times()
        hold = (ft >= phases["lift_start"] + sc.forearm.lift_duration) & (ft <= phases["hold_end"])
        force = float(np.sum(f.data()[:, hold], axis=0).mean()) if hold.any() else 0.0
        res = dict(success=bool(a["grasped_and_lifted"] and a["stays_in_hand"]), score=int(r["score"]),
                   grasp_force_N=force, epsilon=float(r["epsilon"]["mean_while_holding"]),
                   real_time_factor=r["real_time_factor"])
    res.update(time_step=float(time_step), slip_lifting_m=a["slip_lifting_m"], slip_lifting_deg=a["slip_lifting_deg"],
               slip_rotating_m=a["slip_rotating_m"], slip_rotating_deg=a["slip_rotating_deg"],
               wall_s=time.perf_counter() - wall0)
    return res


def convergence_failures(outcomes: list[dict], tol: Tolerances = TOLERANCES) -> list[str]:
    """Criteria the outcomes (one scenario at several steps) break, compared with the finest step.

    Returns one line per broken criterion; empty when converged.
    """
    ref = min(outcomes, key=lambda o: o["time_step"])
    bad = []
    for o in outcomes:
        dt = f"{o['time_step'] * 1e3:g} ms"
        if not o["success"]:
            bad.append(f"{dt}: no success (score {o['score']})")
        if o["score"] != ref["score"]:
            bad.append(f"{dt}: score {o['score']} != {ref['score']} at the finest step")
        for k in ("slip_lifting_m", "slip_rotating_m"):
            if abs(o[k] - ref[k]) > tol.slip_m:
                bad.append(f"{dt}: {k} {o[k] * 1e3:.2f} mm vs {ref[k] * 1e3:.2f} mm (tolerance {tol.slip_m * 1e3:g} mm)")
        for k in ("slip_lifting_deg", "slip_rotating_deg"):
            if abs(o[k] - ref[k]) > tol.slip_deg:
                bad.append(f"{dt}: {k} {o[k]:.2f} vs {ref[k]:.2f} deg (tolerance {tol.slip_deg:g} deg)")
        for k, rel in (("grasp_force_N", tol.grasp_force_rel), ("epsilon", tol.epsilon_rel)):
            if o.get(k) is not None and ref.get(k):
                if abs(o[k] - ref[k]) > rel * abs(ref[k]):
                    bad.append(f"{dt}: {k} {o[k]:.3g} vs {ref[k]:.3g} (tolerance {rel:.0%})")
    return bad
