"""The simulated human hand grasping an object: soft synergies (Bicchi et al. 2011; thesis 3.1.4).

:func:`build_human_hand_station` places the 22-joint human hand (``plant.human_hand``) at a given
pose relative to an object of ``plant.objects``; every joint is position controlled with a
stiffness (Drake's PD-controlled joint actuators, solved implicitly by SAP). A grasp is applied
as a soft synergy: the joints are driven towards a reference posture that lies past the object,
the fingers stop where they touch it, and the joint stiffness times the remaining angle sets the
contact force. :func:`soft_synergy_grasp` runs that and returns the contacts and the grasp's
Ferrari-Canny epsilon.

Joint stiffness: ``JOINT_STIFFNESS_NM_RAD`` = 0.5 N m/rad for every joint, the order of the
finger joints' stiffness in a moderate grasp (the index MCP's passive stiffness is 0.1-0.3
N m/rad, Kuo and Deshpande 2012; active co-contraction raises it several-fold, Milner and
Franklin 1998). The object is held fixed in space while the hand closes, as in the thesis'
Simox evaluation, so epsilon describes the hand's contacts and nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, ContactModel, DiscreteContactApproximation,
                                     MultibodyPlant)
from pydrake.multibody.tree import PdControllerGains
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_prosthesis.errors import UserError
from drake_prosthesis.metrics.epsilon import ferrari_canny_l1
from drake_prosthesis.plant.human_hand import (FINGERS, HUMAN_JOINTS_22, LOWER_22, UPPER_22, check_posture,
                                               make_human_hand_sdf)
from drake_prosthesis.plant.objects import combined_friction_with_object, get_object
from drake_prosthesis.resources import models_dir

JOINT_STIFFNESS_NM_RAD = 0.5
"""Stiffness of every joint of the simulated human hand, N m/rad (see the module docstring)."""
JOINT_DAMPING_RATIO = 0.05
"""Damping of the joint position control, N m s/rad per N m/rad of stiffness."""
OPEN_POSTURE = np.clip(np.zeros(22), LOWER_22, UPPER_22)
"""The open hand the grasps start from: every joint at 0 (extended fingers) within its limits."""


@dataclass
class HumanHandStation:
    """Handles into the diagram built by :func:`build_human_hand_station`."""

    diagram: object
    plant: MultibodyPlant
    scene_graph: object
    hand: object
    """Model instance of the hand."""
    object_instance: object
    object_body: object
    reference: TrajectorySource
    """The reference posture trajectory (replace with ``set_reference``)."""
    X_WO: RigidTransform = field(default_factory=RigidTransform)

    def joint(self, name: str):
        return self.plant.GetJointByName(name, self.hand)

    def positions(self, context) -> np.ndarray:
        """Joint angles (22,) rad in :data:`HUMAN_JOINTS_22` order."""
        pc = self.plant.GetMyContextFromRoot(context)
        return np.array([self.joint(j).get_angle(pc) for j in HUMAN_JOINTS_22])


def build_human_hand_station(object_name: str, X_OH: RigidTransform, hand_length_m: float = 0.18,
                             reference: PiecewisePolynomial | None = None, time_step: float = 0.001,
                             stiffness: float = JOINT_STIFFNESS_NM_RAD, meshcat=None,
                             table: bool = False) -> HumanHandStation:
    """The human hand at pose ``X_OH`` (hand frame in the object frame) around a fixed object.

    Parameters
    ----------
    object_name : str
        An object of ``drake_prosthesis.plant.objects.OBJECTS``.
    X_OH : RigidTransform
        The hand (palm) frame in the object's frame, m.
    hand_length_m : float
        Wrist to middle fingertip, m; segment lengths scale with it.
    reference : PiecewisePolynomial, optional
        Reference posture over time (22 rows, rad); default: the open hand.
    time_step : float
        Plant step, s (SAP solver).
    stiffness : float
        Joint stiffness, N m/rad.
    table : bool
        Add the simulation core's table under the object (its top at the object's bottom), so the
        fingers stop on it as they do when grasping from a table; default: the object alone in
        space, as in the thesis' Simox evaluation.
    """
    spec = get_object(object_name)
    if not (math.isfinite(stiffness) and stiffness > 0):
        raise UserError(f"stiffness: must be a positive number of N m/rad, got {stiffness}")
    b = DiagramBuilder()
    plant, sg = AddMultibodyPlantSceneGraph(b, time_step=time_step)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kSap)
    plant.set_contact_model(ContactModel.kPoint)  # the 'fast' contact mode of the prosthesis
    parser = Parser(plant)
    parser.package_map().AddPackageXml(str(models_dir() / "package.xml"))
    hand = parser.AddModelsFromString(make_human_hand_sdf(hand_length_m), "sdf")[0]
    obj = parser.AddModels(str(models_dir() / "objects" / f"{spec.name}.sdf"))[0]
    obj_body = plant.GetBodyByName(spec.name, obj) if plant.HasBodyNamed(spec.name, obj) else \
        plant.get_body(plant.GetBodyIndices(obj)[0])
    X_WO = RigidTransform([0.0, 0.0, 0.5])
    plant.WeldFrames(plant.world_frame(), obj_body.body_frame(), X_WO)
    if table:
        top = parser.AddModels(str(models_dir() / "table.sdf"))[0]
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("table_top", top),
                         RigidTransform([0.0, 0.0, X_WO.translation()[2] - spec.height / 2]))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", hand), X_WO @ X_OH)
    plant.set_gravity_enabled(hand, False)
    damping = JOINT_DAMPING_RATIO * stiffness
    for name in HUMAN_JOINTS_22:
        act = plant.AddJointActuator(f"{name}_actuator", plant.GetJointByName(name, hand), 10.0)
        act.set_controller_gains(PdControllerGains(p=stiffness, d=damping))
    plant.Finalize()
    if reference is None:
        reference = PiecewisePolynomial.ZeroOrderHold([0.0, 1.0], np.column_stack([OPEN_POSTURE] * 2))
    src = b.AddNamedSystem("reference", TrajectorySource(reference, output_derivative_order=1))
    b.Connect(src.get_output_port(), plant.get_desired_state_input_port(hand))
    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams, Role

        MeshcatVisualizer.AddToBuilder(b, sg, meshcat, MeshcatVisualizerParams(role=Role.kIllustration))
    diagram = b.Build()
    return HumanHandStation(diagram, plant, sg, hand, obj, obj_body, src, X_WO)


@dataclass
class SoftSynergyGrasp:
    """Outcome of :func:`soft_synergy_grasp`. Positions in the object frame, relative to its centre
    of mass (m); normals unit, pointing into the object; forces N."""

    posture: np.ndarray
    """Final joint angles (22,) rad."""
    reference: np.ndarray
    """The reference posture (22,) rad."""
    contact_points: np.ndarray
    contact_normals: np.ndarray
    contact_forces: np.ndarray
    """(N,) normal force of each contact, N."""
    contact_bodies: list[str]
    """The hand link of each contact."""
    fingers_in_contact: list[str]
    epsilon: float
    """Ferrari-Canny L1 epsilon of the contacts (0: no force closure)."""
    friction: float
    """Coulomb friction of the epsilon computation (Drake's combination of skin and object)."""
    max_joint_speed: float
    """Largest joint speed at the end, rad/s (near 0: the hand has come to rest)."""
    initial_penetration_m: float = 0.0
    """Deepest overlap of the open hand and the object before closing, m (> a few mm: the
    placement puts the hand inside the object, and the contact forces are not a grasp's)."""


def contact_friction() -> float:
    """Drake's combined static friction 2 mu1 mu2 / (mu1 + mu2) of skin and object."""
    from drake_prosthesis.plant.human_hand import SKIN_FRICTION

    return combined_friction_with_object(SKIN_FRICTION[0])


def soft_synergy_grasp(object_name: str, X_OH: RigidTransform, posture, hand_length_m: float = 0.18,
                       close_s: float = 0.6, settle_s: float = 0.4, time_step: float = 0.001,
                       stiffness: float = JOINT_STIFFNESS_NM_RAD, meshcat=None,
                       start_posture=None, table: bool = False) -> SoftSynergyGrasp:
    """Close the human hand from ``start_posture`` (default: the open hand) towards ``posture``
    (22,) rad around a fixed object.

    The reference moves linearly from the start to ``posture`` in ``close_s`` and is held for
    ``settle_s``; the fingers stop at contact (soft synergy: ``posture`` should lie past the
    object). Returns the final posture, the contacts with the object and their epsilon.
    """
    q_ref = np.clip(check_posture(posture, "posture"), LOWER_22, UPPER_22)
    q0 = OPEN_POSTURE if start_posture is None else np.clip(check_posture(start_posture, "start_posture"),
                                                            LOWER_22, UPPER_22)
    traj = PiecewisePolynomial.FirstOrderHold([0.0, close_s, close_s + settle_s + 1.0],
                                              np.column_stack([q0, q_ref, q_ref]))
    st = build_human_hand_station(object_name, X_OH, hand_length_m, traj, time_step, stiffness, meshcat, table)
    sim = Simulator(st.diagram)
    ctx = sim.get_mutable_context()
    pc = st.plant.GetMyMutableContextFromRoot(ctx)
    for name, q in zip(HUMAN_JOINTS_22, q0):
        st.joint(name).set_angle(pc, q)
    depth = _initial_penetration(st, pc)
    sim.AdvanceTo(close_s + settle_s)
    out = _grasp_outcome(st, sim.get_context(), q_ref)
    out.initial_penetration_m = depth
    return out


def _initial_penetration(st: HumanHandStation, plant_context) -> float:
    """Deepest hand-object overlap, m, of the plant context's configuration."""
    query = st.plant.get_geometry_query_input_port().Eval(plant_context)
    obj = set(st.plant.GetCollisionGeometriesForBody(st.object_body))
    depth = 0.0
    for pen in query.ComputePointPairPenetration():
        if (pen.id_A in obj) != (pen.id_B in obj):
            depth = max(depth, float(pen.depth))
    return depth


def _grasp_outcome(st: HumanHandStation, context, q_ref: np.ndarray) -> SoftSynergyGrasp:
    plant = st.plant
    pc = plant.GetMyContextFromRoot(context)
    results = plant.get_contact_results_output_port().Eval(pc)
    X_WO = plant.EvalBodyPoseInWorld(pc, st.object_body)
    com_O = st.object_body.CalcCenterOfMassInBodyFrame(pc)
    X_OW = X_WO.inverse()
    pts, nrm, frc, bodies = [], [], [], []
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        a, b = info.bodyA_index(), info.bodyB_index()
        if st.object_body.index() not in (a, b):
            continue
        other = plant.get_body(b if a == st.object_body.index() else a)
        if other.model_instance() != st.hand:
            continue
        n_W = info.point_pair().nhat_BA_W  # from B into A
        n_into = n_W if a == st.object_body.index() else -n_W  # into the object
        p_O = X_OW @ info.contact_point() - com_O
        f = float(np.dot(info.contact_force(), n_W))
        pts.append(p_O)
        nrm.append(X_OW.rotation() @ n_into)
        frc.append(abs(f))
        bodies.append(other.name())
    pts = np.array(pts).reshape(-1, 3)
    nrm = np.array(nrm).reshape(-1, 3)
    mu = contact_friction()
    eps = ferrari_canny_l1(pts, nrm / np.linalg.norm(nrm, axis=1, keepdims=True), mu) if len(pts) else 0.0
    fingers = sorted({b.split("_")[0] for b in bodies if b.split("_")[0] in FINGERS},
                     key=FINGERS.index)
    v = plant.GetVelocities(pc, st.hand)
    return SoftSynergyGrasp(st.positions(context), q_ref, pts, nrm, np.array(frc), bodies, fingers,
                            float(eps), mu, float(np.max(np.abs(v))) if v.size else 0.0)
