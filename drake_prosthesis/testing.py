"""Small rigs for tests and calibration: the station with the hand held still in the air."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import AddContactMaterial, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_prosthesis.simulation.scenario import Scenario
from drake_prosthesis.simulation.station import build_station


HAND_IN_AIR = np.array([0.0, -0.3, 0.35, 0.0, 0.0, 0.0])


def stopper_fixture(points_in_palm: list[tuple[float, float, float]], radius: float = 0.006):
    """``customize`` hook welding rigid spheres to the palm at the given palm-frame points."""

    def customize(plant, hand):
        palm = plant.GetBodyByName("palm", hand)
        for k, p in enumerate(points_in_palm):
            body = plant.AddRigidBody(f"stopper_{k}", hand, SpatialInertia(0.01, [0, 0, 0], UnitInertia.SolidSphere(radius)))
            plant.WeldFrames(palm.body_frame(), body.body_frame(), RigidTransform(list(p)))
            props = ProximityProperties()
            AddContactMaterial(dissipation=3.0, point_stiffness=2e5, friction=CoulombFriction(0.6, 0.5), properties=props)
            plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(radius), f"stopper_{k}", props)

    return customize


@dataclass
class RigRun:
    times: np.ndarray
    motor_state: np.ndarray
    """(6, T): positions (turns) then velocities (turns/s) of [thumb, fingers, wrist]."""
    joint_angles: dict
    """joint name -> (T,) rad."""
    station: object
    contact_results: object


def run_hand_in_air(command: PiecewisePolynomial, duration: float, customize=None,
                    scenario: Scenario | None = None, log_period: float = 0.005,
                    mount_pose=None) -> RigRun:
    """Hold the hand still in the air, play ``command`` (3: thumb, fingers, wrist rad).

    ``mount_pose``: mount positions (x, y, z, yaw, pitch, roll), default ``HAND_IN_AIR``.
    """
    pose = np.asarray(HAND_IN_AIR if mount_pose is None else mount_pose, float)
    scenario = scenario or Scenario()
    st = build_station(scenario, customize=customize)
    b = DiagramBuilder()
    s = b.AddSystem(st.diagram)
    src = b.AddSystem(ConstantVectorSource(np.r_[pose, np.zeros(6)]))
    b.Connect(src.get_output_port(), s.GetInputPort("forearm_desired_state"))
    hs = b.AddSystem(TrajectorySource(command))
    b.Connect(hs.get_output_port(), s.GetInputPort("hand_command"))
    mlog = LogVectorOutput(s.GetOutputPort("motor_state"), b, log_period)
    xlog = LogVectorOutput(s.GetOutputPort("plant_state"), b, log_period)
    d = b.Build()
    sim = Simulator(d)
    ctx = sim.get_mutable_context()
    pc = st.plant.GetMyMutableContextFromRoot(ctx)
    st.plant.SetPositions(pc, st.mount, pose)
    st.plant.SetFreeBodyPose(pc, st.object_body, RigidTransform([0.4, 0.3, 0.1]))
    st.open_thumb(pc)
    sim.AdvanceTo(duration)
    ml = mlog.FindLog(sim.get_context())
    xl = xlog.FindLog(sim.get_context())
    angles = {}
    for j in st.plant.GetJointIndices(st.hand):
        joint = st.plant.get_joint(j)
        if joint.num_positions() == 1:
            angles[joint.name()] = xl.data()[joint.position_start()]
    results = st.plant.get_contact_results_output_port().Eval(
        st.plant.GetMyContextFromRoot(sim.get_context()))
    return RigRun(ml.sample_times(), ml.data(), angles, st, results)


def step_command(t_step: float, thumb: float, fingers: float, wrist: float = 0.0) -> PiecewisePolynomial:
    return PiecewisePolynomial.ZeroOrderHold(
        [0.0, t_step, 1e3], np.array([[0.0, thumb, thumb], [0.0, fingers, fingers], [0.0, wrist, wrist]])
    )
