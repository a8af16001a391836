"""GraspQuality: Ferrari-Canny epsilon of the simulated grasp, from the plant's contact results.

At a low periodic rate the system collects the contacts between the hand's bodies and the object
body, expresses them in the object frame relative to the object's centre of mass, and evaluates
:func:`drake_prosthesis.metrics.epsilon.ferrari_canny_l1` (thesis 3.1.4 / 4.3.4 use this metric).

* Point contact: one contact per point pair, at ``contact_point()`` with the geometric normal
  ``point_pair().nhat_BA_W`` turned to point into the object.
* Hydroelastic contact: one contact per contact surface, at the surface centroid, with the
  direction of the resultant contact force on the object as the normal (looping over every face in
  Python would cost about 1 ms per surface; centroid and resultant are what the plant already has).

Contacts whose force is below ``min_contact_force_N`` are ignored (touching is not grasping).
Epsilon and the number of contacts used are discrete state, so the outputs cost nothing between
updates and the plant's step does not recompute them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.multibody.plant import ContactResults, MultibodyPlant
from pydrake.multibody.tree import BodyIndex, ModelInstanceIndex, RigidBody
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from drake_prosthesis.metrics.epsilon import ferrari_canny_l1, warm_up

__all__ = ["GraspQualityParams", "GraspQuality"]


@dataclass
class GraspQualityParams:
    """Parameters of :class:`GraspQuality`.

    Attributes
    ----------
    rate_hz : float
        Update rate, Hz. Epsilon costs a few ms per evaluation, so it is not computed every step.
    friction_coefficient : float
        Coulomb friction used for the friction cones (should match the contact model's friction).
    num_edges : int
        Edges of each linearised friction cone.
    torque_scale : float or None
        Torque scale, 1/m; None uses 1 / (largest contact distance from the centre of mass).
    min_contact_force_N : float
        Contacts with a smaller force magnitude are ignored, N.
    """

    rate_hz: float = 10.0
    friction_coefficient: float = 0.5
    num_edges: int = 8
    torque_scale: float | None = None
    min_contact_force_N: float = 0.01

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        if not (np.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise ValueError(f"rate_hz must be > 0, got {self.rate_hz}")
        if not (np.isfinite(self.friction_coefficient) and self.friction_coefficient >= 0):
            raise ValueError(f"friction_coefficient must be >= 0, got {self.friction_coefficient}")
        if int(self.num_edges) != self.num_edges or self.num_edges < 3:
            raise ValueError(f"num_edges must be an integer >= 3, got {self.num_edges}")
        if self.torque_scale is not None and not (np.isfinite(self.torque_scale) and self.torque_scale > 0):
            raise ValueError(f"torque_scale must be > 0 or None, got {self.torque_scale}")
        if not (np.isfinite(self.min_contact_force_N) and self.min_contact_force_N >= 0):
            raise ValueError(f"min_contact_force_N must be >= 0, got {self.min_contact_force_N}")


def _body_indices(plant: MultibodyPlant, bodies) -> set[int]:
    if isinstance(bodies, ModelInstanceIndex):
        return {int(i) for i in plant.GetBodyIndices(bodies)}
    out = set()
    for b in bodies:
        if isinstance(b, ModelInstanceIndex):
            out |= {int(i) for i in plant.GetBodyIndices(b)}
        elif isinstance(b, (BodyIndex, int)):
            out.add(int(b))
        else:
            out.add(int(b.index()))
    return out


class GraspQuality(LeafSystem):
    """Ferrari-Canny L1 epsilon of the grasp between hand bodies and one object body.

    Input ports
    -----------
    contact_results : AbstractValue[ContactResults]
        The plant's ``contact_results`` output.
    body_poses : AbstractValue[list[RigidTransform]]
        The plant's ``body_poses`` output (world poses indexed by BodyIndex).

    Output ports (state)
    --------------------
    epsilon : vector (1,)
        Epsilon at the last update (0 without force closure).
    num_contacts : vector (1,)
        Number of hand-object contacts used at the last update.

    Parameters
    ----------
    plant : MultibodyPlant
        The finalized plant (registered with a SceneGraph for hydroelastic contact).
    object_body : RigidBody or BodyIndex
        The grasped object.
    hand_bodies : iterable of RigidBody / BodyIndex / ModelInstanceIndex, or a ModelInstanceIndex
        Bodies that count as the hand; contacts of the object with anything else (table) are ignored.
    params : GraspQualityParams, optional
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        object_body: RigidBody | BodyIndex,
        hand_bodies: Iterable | ModelInstanceIndex,
        params: GraspQualityParams | None = None,
    ) -> None:
        super().__init__()
        self._params = params or GraspQualityParams()
        self._params.validate()
        if not plant.is_finalized():
            raise ValueError("GraspQuality needs a finalized plant")
        body = plant.get_body(object_body) if isinstance(object_body, BodyIndex) else object_body
        self._object = int(body.index())
        self._hand = _body_indices(plant, hand_bodies)
        if not self._hand:
            raise ValueError("hand_bodies is empty")
        if self._object in self._hand:
            raise ValueError(f"object body {body.name()!r} is also listed as a hand body")
        self._p_BoBcm_B = np.asarray(body.default_com(), dtype=float)
        warm_up()  # compile the epsilon loop at build time, not during the simulation
        # Geometry -> role map for hydroelastic surfaces (which report geometry ids, not bodies).
        self._geometry_role: dict = {}
        if plant.geometry_source_is_registered():
            for g in plant.GetCollisionGeometriesForBody(body):
                self._geometry_role[g] = "object"
            for bi in self._hand:
                for g in plant.GetCollisionGeometriesForBody(plant.get_body(BodyIndex(bi))):
                    self._geometry_role[g] = "hand"

        self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareAbstractInputPort("body_poses", AbstractValue.Make([RigidTransform()]))
        eps_index = self.DeclareDiscreteState(1)
        count_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / self._params.rate_hz, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self.DeclareStateOutputPort("epsilon", eps_index)
        self.DeclareStateOutputPort("num_contacts", count_index)

    @property
    def params(self) -> GraspQualityParams:
        return self._params

    def contacts_in_object_frame(self, context: Context) -> tuple[np.ndarray, np.ndarray]:
        """Hand-object contacts now: points relative to the COM (object frame, m), inward normals.

        Returns
        -------
        points, normals : numpy.ndarray, shape (N, 3)
        """
        results: ContactResults = self.get_input_port(0).Eval(context)
        poses = self.get_input_port(1).Eval(context)
        points, normals = [], []
        fmin = self._params.min_contact_force_N
        for i in range(results.num_point_pair_contacts()):
            info = results.point_pair_contact_info(i)
            a, b = int(info.bodyA_index()), int(info.bodyB_index())
            if a == self._object and b in self._hand:
                sign = 1.0  # nhat_BA_W points from B into A, the object
            elif b == self._object and a in self._hand:
                sign = -1.0
            else:
                continue
            if np.linalg.norm(info.contact_force()) < fmin:
                continue
            points.append(info.contact_point())
            normals.append(sign * np.asarray(info.point_pair().nhat_BA_W))
        for i in range(results.num_hydroelastic_contacts()):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            role_m = self._geometry_role.get(surface.id_M())
            role_n = self._geometry_role.get(surface.id_N())
            if {role_m, role_n} != {"object", "hand"}:
                continue
            force_on_a = np.asarray(info.F_Ac_W().translational())  # body A owns geometry M
            force_on_object = force_on_a if role_m == "object" else -force_on_a
            magnitude = np.linalg.norm(force_on_object)
            if magnitude < max(fmin, 1e-12):
                continue
            points.append(surface.centroid())
            normals.append(force_on_object / magnitude)
        if not points:
            return np.zeros((0, 3)), np.zeros((0, 3))
        X_WB = poses[self._object]
        R_BW = X_WB.rotation().inverse().matrix()
        p_WBcm = X_WB.multiply(self._p_BoBcm_B)
        p = (np.asarray(points) - p_WBcm) @ R_BW.T
        n = np.asarray(normals) @ R_BW.T
        return p, n

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p, n = self.contacts_in_object_frame(context)
        eps = 0.0
        if len(p) >= 2:
            eps = ferrari_canny_l1(
                p, n, self._params.friction_coefficient, self._params.num_edges, self._params.torque_scale
            )
        discrete_state.get_mutable_vector(0).SetAtIndex(0, eps)
        discrete_state.get_mutable_vector(1).SetAtIndex(0, float(len(p)))
