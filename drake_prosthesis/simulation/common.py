"""What both simulation variants share: the result type, the initial state, the advance loop."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from drake_prosthesis.plant.forearm import ForearmPlan
from drake_prosthesis.plant.objects import get_object
from drake_prosthesis.simulation.scenario import Scenario
from drake_prosthesis.simulation.station import Station


@dataclass
class RunResult:
    """One simulation's outcome: the JSON-ready report and the logged signals behind it.

    ``variant`` is ``scripted`` or ``episode`` (``Scenario.variant``). ``signals`` maps log
    names (``state``, ``motor``, ``forces``, ``epsilon``, ... ; an episode also ``activation``,
    ``emg_envelope``, ``display``) to Drake ``VectorLog`` objects; for an episode they are those
    of its last trial. ``times`` (K,) s are the state log's sample times, ``X_PO`` (K, 4, 4) the
    object's pose in the palm frame, ``object_z`` (K,) m its height, ``phases`` the protocol's
    phase times, s.
    """

    variant: str
    report: dict
    signals: dict = field(default_factory=dict)
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    X_PO: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)))
    object_z: np.ndarray = field(default_factory=lambda: np.zeros(0))
    phases: dict = field(default_factory=dict)
    station: Station | None = None
    plan: ForearmPlan | None = None
    action_names: tuple = ()


def set_station_state(station: Station, scenario: Scenario, context, mount_q) -> None:
    """Mount at ``mount_q``, hand open, object resting on the table at its placement."""
    plant = station.plant
    pc = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(pc, station.mount, mount_q)
    spec = get_object(scenario.object.name)
    o = scenario.object
    X = RigidTransform(RollPitchYaw(0, 0, math.radians(o.yaw_deg)), [o.x, o.y, spec.height / 2 + 1e-4])
    plant.SetFreeBodyPose(pc, station.object_body, X)
    station.open_thumb(pc)


def relative_poses(station: Station, states: np.ndarray):
    """Object pose in the palm frame (K, 4, 4) and object height (K,) m for states (nq+nv, K)."""
    plant = station.plant
    ctx = plant.CreateDefaultContext()
    palm = plant.GetBodyByName("palm", station.hand)
    X_PO = np.zeros((states.shape[1], 4, 4))
    z = np.zeros(states.shape[1])
    for k in range(states.shape[1]):
        plant.SetPositionsAndVelocities(ctx, states[:, k])
        Xo = plant.EvalBodyPoseInWorld(ctx, station.object_body)
        Xp = plant.EvalBodyPoseInWorld(ctx, palm)
        X_PO[k] = (Xp.inverse() @ Xo).GetAsMatrix4()
        z[k] = Xo.translation()[2]
    return X_PO, z


def advance(sim, until: float, *, progress: bool = False, desc: str = "simulate",
            done=None, chunk: float = 0.25) -> bool:
    """Advance ``sim`` to ``until`` (s) in ``chunk`` steps, with an optional progress bar.

    ``done()``, if given, is asked after each chunk; True stops early. Returns whether it did.
    """
    bar = None
    if progress:
        from tqdm import tqdm

        fmt = ("{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]" if done is None
               else "{desc}: {n:.1f} sim s (at most {total:.0f}) [{elapsed}]")  # it may end early
        bar = tqdm(total=round(until, 2), unit="sim s", desc=desc, leave=False, bar_format=fmt)
    t, stopped = 0.0, False
    try:
        while t < until - 1e-9:
            t = min(t + chunk, until)
            sim.AdvanceTo(t)
            if bar is not None:
                bar.n = round(t, 2)
                bar.refresh()
            if done is not None and done():
                stopped = True
                break
    finally:
        if bar is not None:
            bar.close()
    return stopped


def write_recording(meshcat, record: Path) -> None:
    """Stop meshcat's recording and write it to ``record`` as a standalone HTML page."""
    meshcat.StopRecording()
    meshcat.PublishRecording()
    Path(record).parent.mkdir(parents=True, exist_ok=True)
    Path(record).write_text(meshcat.StaticHtml())
