"""A cheap, deterministic stand-in for the closed-loop episode, to exercise the study machinery.

:func:`fake_episode` takes an episode spec (see :func:`drake_prosthesis.study.spec.plan_episodes`)
and returns metrics of the same shape as the real episode in microseconds, without simulating
anything. Its numbers are arbitrary and mean nothing about the control schemes; it exists for
tests, for dry runs of a study file (``episode_function:
drake_prosthesis.study.fake_episode:fake_episode``) and for measuring executor overhead.

The environment variable ``DRAKE_PROSTHESIS_FAKE_EPISODE_S`` makes each call sleep that many
seconds of wall time (tests use it to interrupt a study in the middle), and
``DRAKE_PROSTHESIS_FAKE_EPISODE_FAULTS`` (``episode_id=fault,...``) makes chosen episodes
misbehave as a broken episode could: ``hang`` (sleeps for an hour), ``exit`` (raises
SystemExit), ``die`` (the process ends at once, ``os._exit``), ``kill`` (SIGKILL to itself).
"""

from __future__ import annotations

import os
import time

import numpy as np

# Arbitrary per-scheme constants (time scale, commands, effort per command).
_SCHEME = {"csc": (9.0, 9, 20.0), "sac": (7.5, 2, 30.0), "sap": (8.0, 4, 25.0)}


def _misbehave(episode_id: str) -> None:
    faults = dict(item.split("=", 1) for item in
                  os.environ.get("DRAKE_PROSTHESIS_FAKE_EPISODE_FAULTS", "").split(",") if "=" in item)
    fault = faults.get(episode_id)
    if fault == "hang":
        time.sleep(3600.0)
    elif fault == "exit":
        raise SystemExit(3)
    elif fault == "die":
        os._exit(7)
    elif fault == "kill":
        import signal

        os.kill(os.getpid(), signal.SIGKILL)


def fake_episode(spec: dict) -> dict:
    """Metrics of a fake episode, a pure function of ``spec`` (seeded by ``spec['seed']``)."""
    _misbehave(str(spec.get("episode_id")))
    sleep = float(os.environ.get("DRAKE_PROSTHESIS_FAKE_EPISODE_S", "0") or 0)
    if sleep > 0:
        time.sleep(sleep)
    rng = np.random.default_rng(int(spec["seed"]))
    t_scale, n_cmd, effort = _SCHEME[spec["scheme"]]
    # a subject's own speed: the same in every episode of that subject
    speed = float(np.exp(0.2 * np.random.default_rng([int(spec.get("subject_seed", 0)),
                                                      int(spec.get("subject_index", 0))]).standard_normal()))
    attempts, success = 1, bool(rng.random() < 0.8)
    while not success and attempts < int(spec.get("options", {}).get("max_attempts", 2)):
        attempts += 1
        success = bool(rng.random() < 0.8)
    grasp_time = float(t_scale * speed * np.exp(0.25 * rng.standard_normal()) * attempts)
    commands = int(n_cmd * attempts + rng.integers(0, 3))
    return {
        "success": success,
        "score": 4 if success else int(rng.integers(0, 2)),
        "grasp_time_s": grasp_time if success else None,
        "attempts": attempts,
        "emg_commands": commands,
        "integrated_emg_mVs": float(commands * effort * np.exp(0.2 * rng.standard_normal())),
        "sim_time_s": grasp_time + 8.0,
        "wall_time_s": sleep,
    }
