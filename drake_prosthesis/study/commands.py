"""Command groups ``drake-prosthesis evaluate`` (evaluations that run the simulated prosthesis)
and ``drake-prosthesis study`` (virtual user studies, :mod:`drake_prosthesis.study.study_commands`)."""

from __future__ import annotations

import argparse


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``evaluate`` command group (``generated-grasps``) and the ``study`` group."""
    from drake_prosthesis.study.generated_grasps_commands import register_evaluate

    ev = subparsers.add_parser("evaluate", help="evaluate grasps on the simulated prosthesis",
                               description="Evaluations on the simulated prosthesis (thesis ch. 5).")
    sub = ev.add_subparsers(dest="evaluate_command", metavar="EVALUATION")
    sub.required = True
    register_evaluate(sub)

    from drake_prosthesis.study.study_commands import register_study

    register_study(subparsers)
    return ev
