"""The person wearing the prosthesis, closed-loop, and a small forearm rig to test sensors on.

See :class:`VirtualUser`. :func:`add_forearm_rig` builds a stand-in for the simulation core's
station (a palm box on a position-controlled 6-DoF forearm mount, with the station's frame
names) so sensors and the virtual user can be exercised without the full hand model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, Cylinder
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, CoulombFriction,
                                     DiscreteContactApproximation, MultibodyPlant)
from pydrake.multibody.tree import (FixedOffsetFrame, PdControllerGains, PrismaticJoint,
                                    RevoluteJoint, SpatialInertia, UnitInertia)
from pydrake.systems.framework import DiagramBuilder

MOUNT_JOINTS = ("mount_x", "mount_y", "mount_z", "mount_roll", "mount_pitch", "mount_yaw")


@dataclass
class ForearmRig:
    """Handles into a diagram built by :func:`add_forearm_rig`."""

    plant: MultibodyPlant
    scene_graph: object
    prosthesis: object
    """Model instance ``"prosthesis"`` (the mount and the palm)."""
    objects: dict
    """Object name -> model instance (one body ``"object"`` each)."""

    @property
    def desired_state_input_port(self):
        """Mount desired state (12,): x, y, z (m), roll, pitch, yaw (rad), then their rates."""
        return self.plant.get_desired_state_input_port(self.prosthesis)

    def set_mount_pose(self, plant_context, pose6: np.ndarray) -> None:
        """Set the mount joints to ``pose6`` = (x, y, z, roll, pitch, yaw) with zero velocity."""
        for name, q in zip(MOUNT_JOINTS, pose6):
            j = self.plant.GetJointByName(name, self.prosthesis)
            j.set_translation(plant_context, q) if isinstance(j, PrismaticJoint) else j.set_angle(plant_context, q)


def add_forearm_rig(builder: DiagramBuilder, time_step: float = 0.001,
                    objects: dict | None = None, palm_size=(0.09, 0.075, 0.028),
                    gravity_on_objects: bool = False) -> ForearmRig:
    """Add a plant with a palm box on a PD-controlled 6-DoF mount, and optional objects.

    Mount kinematics: prismatic x, y, z in world, then revolute roll (about x), pitch (y), yaw (z),
    i.e. ``R_WF = Rx(roll) Ry(pitch) Rz(yaw)`` for the forearm frame F (x toward the fingers,
    z out of the back of the hand). The palm body ``"palm"`` is F turned by pi about x, so its
    +z is volar (out of the palm) like the hand model; frames ``"imu"`` (palm axes),
    ``"tof_sensor"`` and ``"palm_camera"`` (+z out of the palm, on its surface) sit on it.
    At zero pose the palm faces straight down (-z world): a level, top-grasp hand.

    Parameters
    ----------
    objects : dict, optional
        name -> (shape, X_WO) with shape a ``pydrake.geometry`` ``Box`` or ``Cylinder``; each
        becomes a model instance ``name`` with one body ``"object"`` welded to the world (or free
        when ``gravity_on_objects`` is True... it then rests under gravity).
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=time_step)
    plant.set_discrete_contact_approximation(DiscreteContactApproximation.kLagged)
    inst = plant.AddModelInstance("prosthesis")
    small = SpatialInertia(0.05, np.zeros(3), UnitInertia.SolidSphere(0.01))
    parent = plant.world_frame()
    kinds = [("mount_x", PrismaticJoint, [1, 0, 0]), ("mount_y", PrismaticJoint, [0, 1, 0]),
             ("mount_z", PrismaticJoint, [0, 0, 1]), ("mount_roll", RevoluteJoint, [1, 0, 0]),
             ("mount_pitch", RevoluteJoint, [0, 1, 0]), ("mount_yaw", RevoluteJoint, [0, 0, 1])]
    bodies = []
    for name, J, axis in kinds:
        body = plant.AddRigidBody(name + "_link", inst, small) if name != "mount_yaw" else \
            plant.AddRigidBody("forearm", inst, small)
        plant.AddJoint(J(name, parent, body.body_frame(), axis))
        parent = body.body_frame()
        bodies.append(body)
    lx, ly, lz = palm_size
    palm = plant.AddRigidBody("palm", inst, SpatialInertia.SolidBoxWithMass(0.3, lx, ly, lz))
    plant.WeldFrames(bodies[-1].body_frame(), palm.body_frame(), RigidTransform(RotationMatrix.MakeXRotation(np.pi)))
    plant.RegisterVisualGeometry(palm, RigidTransform(), Box(lx, ly, lz), "palm", [0.8, 0.7, 0.6, 1.0])
    plant.RegisterCollisionGeometry(palm, RigidTransform(), Box(lx, ly, lz), "palm", CoulombFriction(0.8, 0.6))
    surface = RigidTransform([0.0, 0.0, lz / 2 + 0.001])
    plant.AddFrame(FixedOffsetFrame("imu", palm.body_frame(), RigidTransform()))
    plant.AddFrame(FixedOffsetFrame("tof_sensor", palm.body_frame(), surface))
    plant.AddFrame(FixedOffsetFrame("palm_camera", palm.body_frame(),
                                    RigidTransform(RotationMatrix.MakeZRotation(-np.pi / 2), surface.translation())))
    out = {}
    for oname, (shape, X_WO) in (objects or {}).items():
        oi = plant.AddModelInstance(oname)
        ob = plant.AddRigidBody("object", oi, SpatialInertia.SolidBoxWithMass(0.3, 0.05, 0.05, 0.1))
        plant.RegisterVisualGeometry(ob, RigidTransform(), shape, oname, [0.9, 0.2, 0.1, 1.0])
        plant.RegisterCollisionGeometry(ob, RigidTransform(), shape, oname, CoulombFriction(0.8, 0.6))
        if not gravity_on_objects:
            plant.WeldFrames(plant.world_frame(), ob.body_frame(), X_WO)
        else:
            plant.SetDefaultFreeBodyPose(ob, X_WO)
        out[oname] = oi
    gains = [(4000.0, 130.0)] * 3 + [(40.0, 0.5)] * 3
    for (name, _, _), (kp, kd) in zip(kinds, gains):
        act = plant.AddJointActuator(name, plant.GetJointByName(name, inst))
        act.set_controller_gains(PdControllerGains(p=kp, d=kd))
    plant.set_gravity_enabled(inst, False)
    plant.Finalize()
    return ForearmRig(plant, scene_graph, inst, out)
