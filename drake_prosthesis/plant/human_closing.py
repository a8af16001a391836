"""The simulated human hand closing gradually onto an object until contact (kinematic).

Thesis 4.3.4 evaluates force patterns on the MMM hand in Simox with the recorded posture and hand
pose, "optimized ... by gradually closing the fingers until grasp contact is established".
:func:`close_until_contact` does that with Drake's signed distances between the hand model's
capsules (``plant.human_hand``) and the object's primitive, and returns the pads' contacts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

from drake_prosthesis.errors import UserError
from drake_prosthesis.plant.human_hand import (FINGERS, HUMAN_JOINTS_22, LOWER_22, UPPER_22, check_posture,
                                               make_human_hand_sdf)


#: Flexion joints of each finger, closed together by :func:`close_until_contact`.
FINGER_FLEXION = {"thumb": ("TCMC", "TMCP", "TIP"), "index": ("IMCP", "IPIP", "IDIP"),
                  "middle": ("MMCP", "MPIP", "MDIP"), "ring": ("RMCP", "RPIP", "RDIP"),
                  "little": ("LMCP", "LPIP", "LDIP")}
#: A pad counts as on the object within this distance of its surface, m: a finger that touches
#: with its tip or side leaves the pad centres of the phalanx up to about one phalanx radius off
#: the surface (measured on a palmar pinch of the marker: thumb and index distal pads 9-11 mm).
PAD_ON_OBJECT_M = 0.012


@dataclass
class ContactClosure:
    """Outcome of :func:`close_until_contact`; positions in the hand frame, m."""

    posture: np.ndarray
    """The posture (22,) rad at which each finger touches the object (or its closing end)."""
    fingers_in_contact: list[str]
    pad_points: np.ndarray
    """(18, 3) the pads' nearest points on the object's surface (the pad centre where off it)."""
    pad_normals: np.ndarray
    """(18, 3) unit normals into the object at those points (the pad's own normal where off it)."""
    pad_on_object: np.ndarray
    """(18,) bool: the pad lies within ``PAD_ON_OBJECT_M`` of the surface."""
    object_center: np.ndarray
    """(3,) the object's centre of mass (its primitive's centre), hand frame."""


def _primitive_shape(primitive):
    from pydrake.geometry import Box, Cylinder, Sphere

    kind, s = primitive.shape, primitive.size_m
    if kind == "cylinder":
        return Cylinder(s[0] / 2, s[1])
    if kind == "sphere":
        return Sphere(s[0] / 2)
    if kind == "box":
        return Box(*s)
    raise UserError(f"object {primitive.name!r}: no collision shape for a {kind!r} primitive")


def close_until_contact(primitive, X_HO: RigidTransform, posture, hand_length_m: float,
                        opening_rad: float = 0.5, overshoot_rad: float = 0.35,
                        steps: int = 85) -> ContactClosure:
    """Close each finger of the human hand gradually onto a fixed object until it touches it
    (thesis 4.3.4: "gradually closing the fingers until grasp contact is established").

    Every finger starts ``opening_rad`` more open than the recorded ``posture`` (22,) rad in its
    flexion joints (the fully extended finger where that still touches the object) and closes in
    ``steps`` equal steps to ``overshoot_rad`` past it; it stops at the first step where one of
    its links touches the object. Abduction joints keep the recorded angles. Kinematic (Drake
    signed distances between the hand's capsules and the object), no dynamics.

    Parameters
    ----------
    primitive : ``datasets.study_objects.ObjectShape`` (the object as the recording models it)
    X_HO : the object's pose in the hand frame (RigidTransform)
    """
    from pydrake.geometry import ProximityProperties
    from pydrake.multibody.tree import SpatialInertia, UnitInertia

    from drake_prosthesis.plant.human_hand import JIDX, PRESSURE_PADS_18, HumanHand

    q_rec = np.clip(check_posture(posture, "posture"), LOWER_22, UPPER_22)
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlantSceneGraph(b, time_step=0.0)
    parser = Parser(plant)
    hand = parser.AddModelsFromString(make_human_hand_sdf(hand_length_m), "sdf")[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", hand), RigidTransform())
    body = plant.AddRigidBody("grasped_object", plant.AddModelInstance("grasped_object"),
                              SpatialInertia(1.0, np.zeros(3), UnitInertia.SolidSphere(0.01)))
    plant.RegisterCollisionGeometry(body, RigidTransform(), _primitive_shape(primitive), "object", ProximityProperties())
    plant.Finalize()  # the object stays a free body, so its contact with the (welded) palm counts
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetFreeBodyPose(pc, body, X_HO)
    obj = set(plant.GetCollisionGeometriesForBody(body))
    finger_of = {}
    for bi in plant.GetBodyIndices(hand):
        name = plant.get_body(bi).name()
        for g in plant.GetCollisionGeometriesForBody(plant.get_body(bi)):
            finger_of[g] = name.split("_")[0]

    def set_q(q):
        for name, v in zip(HUMAN_JOINTS_22, q):
            plant.GetJointByName(name, hand).set_angle(pc, float(v))

    def touching() -> set:
        query = plant.get_geometry_query_input_port().Eval(pc)
        out = set()
        for sd in query.ComputeSignedDistancePairwiseClosestPoints(0.0):
            a, c = sd.id_A, sd.id_B
            if (a in obj) != (c in obj) and sd.distance <= 0.0:
                out.add(finger_of.get(c if a in obj else a))
        return out

    q = q_rec.copy()
    start, end = {}, {}
    for f, joints in FINGER_FLEXION.items():
        idx = [JIDX[j] for j in joints]
        start[f] = np.clip(q_rec[idx] - opening_rad, LOWER_22[idx], UPPER_22[idx])
        end[f] = np.clip(q_rec[idx] + overshoot_rad, LOWER_22[idx], UPPER_22[idx])
        q[idx] = start[f]
    set_q(q)
    for f in [f for f in FINGER_FLEXION if f in touching()]:  # still on the object: open fully
        idx = [JIDX[j] for j in FINGER_FLEXION[f]]
        start[f] = np.clip(np.zeros(len(idx)), LOWER_22[idx], UPPER_22[idx])
        q[idx] = start[f]
    set_q(q)
    closing = [f for f in FINGER_FLEXION if f not in touching()]
    done = set()
    for k in range(1, steps + 1):
        s = k / steps
        for f in closing:
            if f in done:
                continue
            idx = [JIDX[j] for j in FINGER_FLEXION[f]]
            q[idx] = start[f] + s * (end[f] - start[f])
        set_q(q)
        hit = touching()
        done |= {f for f in closing if f in hit}
        if len(done) == len(closing):
            break
    fingers = [f for f in FINGERS if f in done or f in touching()]
    pads, normals = HumanHand(hand_length_m).pad_frames(q)
    query = plant.get_geometry_query_input_port().Eval(pc)
    points, nrm, on = pads.copy(), normals.copy(), np.zeros(len(PRESSURE_PADS_18), bool)
    for i, p in enumerate(pads):
        best = None
        for sd in query.ComputeSignedDistanceToPoint(p, PAD_ON_OBJECT_M):
            if sd.id_G in obj and (best is None or sd.distance < best.distance):
                best = sd
        if best is None or not np.all(np.isfinite(best.grad_W)) or np.linalg.norm(best.grad_W) < 1e-9:
            continue
        points[i] = query.GetPoseInWorld(best.id_G) @ best.p_GN
        nrm[i] = -np.asarray(best.grad_W) / np.linalg.norm(best.grad_W)
        on[i] = True
    return ContactClosure(q, fingers, points, nrm, on, np.asarray(X_HO.translation(), dtype=float))
