"""Small rigs for tests and calibration: the station with the hand held still in the air, and a
bare palm on the forearm mount for sensor and virtual-user tests."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, CoulombFriction,
                                     DiscreteContactApproximation, MultibodyPlant)
from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_prosthesis.plant.forearm import MOUNT_JOINTS, add_forearm_mount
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


@dataclass
class ForearmRig:
    """Handles into a diagram built by :func:`add_forearm_rig`."""

    plant: MultibodyPlant
    scene_graph: object
    prosthesis: object
    """Model instance ``"prosthesis"`` (the palm and its sensor frames)."""
    mount: object
    """Model instance ``"forearm_mount"`` (the station's 6-DoF mount)."""
    objects: dict
    """Object name -> model instance (one body ``"object"`` each)."""

    @property
    def desired_state_input_port(self):
        """Mount desired state (12,): x, y, z (m), yaw, pitch, roll (rad), then their rates."""
        return self.plant.get_desired_state_input_port(self.mount)

    def set_mount_pose(self, plant_context, q: np.ndarray) -> None:
        """Set the mount joints to ``q`` = (x, y, z, yaw, pitch, roll) with zero velocity."""
        for name, qi in zip(MOUNT_JOINTS, q):
            j = self.plant.GetJointByName(name, self.mount)
            j.set_translation(plant_context, qi) if isinstance(j, PrismaticJoint) else j.set_angle(plant_context, qi)


def add_forearm_rig(builder: DiagramBuilder, time_step: float = 0.001,
                    objects: dict | None = None, palm_size=(0.09, 0.075, 0.028)) -> ForearmRig:
    """Add a plant with a palm box on the station's forearm mount, and optional fixed objects.

    The mount is :func:`drake_prosthesis.plant.forearm.add_forearm_mount` (joints x, y, z,
    yaw, pitch, roll; ``R_WP = Rz(yaw) Ry(pitch) Rx(roll)``); the palm body ``"palm"`` is welded
    to its last link like the hand's shaft, so its frame is the hand model's palm frame (+x
    distal, +z volar). Roll = pi is a level hand with the palm facing down (top grasp).
    Frames ``"imu"`` (palm axes), ``"tof_sensor"`` and ``"palm_camera"`` (+z out of the palm,
    on its surface; the camera turned like the hand model's) sit on the palm.

    Parameters
    ----------
    objects : dict, optional
        name -> (shape, X_WO) with shape a ``pydrake.geometry`` shape; each becomes a model
        instance ``name`` with one body ``"object"`` welded to the world at X_WO.
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kLagged)
    mount, last = add_forearm_mount(plant)
    inst = plant.AddModelInstance("prosthesis")
    lx, ly, lz = palm_size
    palm = plant.AddRigidBody("palm", inst, SpatialInertia.SolidBoxWithMass(0.3, lx, ly, lz))
    plant.WeldFrames(last.body_frame(), palm.body_frame(), RigidTransform())
    plant.RegisterVisualGeometry(palm, RigidTransform(), Box(lx, ly, lz), "palm", [0.8, 0.7, 0.6, 1.0])
    plant.RegisterCollisionGeometry(palm, RigidTransform(), Box(lx, ly, lz), "palm", CoulombFriction(0.8, 0.6))
    surface = [0.0, 0.0, lz / 2 + 0.001]
    plant.AddFrame(FixedOffsetFrame("imu", palm.body_frame(), RigidTransform()))
    plant.AddFrame(FixedOffsetFrame("tof_sensor", palm.body_frame(), RigidTransform(surface)))
    plant.AddFrame(FixedOffsetFrame("palm_camera", palm.body_frame(),
                                    RigidTransform(RotationMatrix.MakeZRotation(-np.pi / 2), surface)))
    out = {}
    for oname, (shape, X_WO) in (objects or {}).items():
        oi = plant.AddModelInstance(oname)
        ob = plant.AddRigidBody("object", oi, SpatialInertia.SolidBoxWithMass(0.3, 0.05, 0.05, 0.1))
        plant.RegisterVisualGeometry(ob, RigidTransform(), shape, oname, [0.9, 0.2, 0.1, 1.0])
        plant.RegisterCollisionGeometry(ob, RigidTransform(), shape, oname, CoulombFriction(0.8, 0.6))
        plant.WeldFrames(plant.world_frame(), ob.body_frame(), X_WO)
        out[oname] = oi
    plant.set_gravity_enabled(inst, False)
    plant.Finalize()
    return ForearmRig(plant, scene_graph, inst, mount, out)
