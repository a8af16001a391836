"""The person wearing the prosthesis, closed-loop, and a small forearm rig to test sensors on.

See :class:`VirtualUser`. :func:`add_forearm_rig` builds a stand-in for the simulation core's
station (a palm box on a position-controlled 6-DoF forearm mount, with the station's frame
names) so sensors and the virtual user can be exercised without the full hand model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import (AddMultibodyPlantSceneGraph, CoulombFriction,
                                     DiscreteContactApproximation, MultibodyPlant)
from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, SpatialInertia
from pydrake.systems.framework import DiagramBuilder

from drake_prosthesis.systems.forearm import MOUNT_JOINTS, add_forearm_mount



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

    The mount is :func:`drake_prosthesis.systems.forearm.add_forearm_mount` (joints x, y, z,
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
