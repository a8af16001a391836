"""Experiments on the simulated prosthesis.

Virtual user studies (thesis 5.4.2, ``drake-prosthesis study``): :mod:`.spec` (study files and
the counterbalanced plan), :mod:`.executors` (local processes, Ray), :mod:`.results`
(append-only results), :mod:`.runner` (run / resume), :mod:`.episodes` (the closed-loop episode
as a study episode), :mod:`.analysis` and :mod:`.report`; see docs/study.md.
Synergy-generated grasps (``drake-prosthesis evaluate generated-grasps``): :mod:`.generated_grasps`.
"""
