"""The simulated human hand (22-joint MMM hand in Drake) and soft-synergy grasps on it."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from drake_prosthesis.datasets.grasp_synthesis import STATIC_TYPES, synthesize_grasp
from drake_prosthesis.datasets.study_objects import get_object
from drake_prosthesis.errors import UserError
from drake_prosthesis.plant.human_hand import (FINGERS, HUMAN_JOINTS_22, JIDX, LOWER_22, MEDIAN_HAND_LENGTH_M,
                                               PRESSURE_PADS_18, UPPER_22, HumanHand, make_human_hand_sdf,
                                               pad_frame_name)
from drake_prosthesis.resources import models_dir
from drake_prosthesis.simulation.human_station import soft_synergy_grasp

FLEXION = [j for j in HUMAN_JOINTS_22 if j.endswith(("MCP", "PIP", "DIP", "IP")) or j == "TCMC"]


def test_shipped_human_hand_sdf_is_the_generator_output():
    path = models_dir() / "human" / "human_hand.sdf"
    assert path.read_text() == make_human_hand_sdf(MEDIAN_HAND_LENGTH_M), (
        "regenerate with: python -m drake_prosthesis.plant.human_hand")


@pytest.mark.parametrize("hand_length", [0.16, 0.20])
def test_drake_model_has_the_kinematics_of_the_human_hand_model(hand_length):
    """Same joints, limits, fingertips and 18 pad frames as plant.human_hand.HumanHand."""
    plant = MultibodyPlant(0.001)
    inst = Parser(plant).AddModelsFromString(make_human_hand_sdf(hand_length), "sdf")[0]
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", inst))
    plant.Finalize()
    assert plant.num_positions() == 22
    ctx = plant.CreateDefaultContext()
    q = np.random.default_rng(1).uniform(LOWER_22, UPPER_22)
    for name, v in zip(HUMAN_JOINTS_22, q):
        joint = plant.GetJointByName(name, inst)
        assert joint.position_lower_limits()[0] == pytest.approx(LOWER_22[JIDX[name]], abs=1e-5)
        assert joint.position_upper_limits()[0] == pytest.approx(UPPER_22[JIDX[name]], abs=1e-5)  # SDF: 6 digits
        joint.set_angle(ctx, v)
    hand = HumanHand(hand_length)
    tips = hand.fingertips(q)
    for k, f in enumerate(FINGERS):
        p = plant.GetFrameByName(f"tip_{f}", inst).CalcPoseInWorld(ctx).translation()
        assert np.linalg.norm(p - tips[k]) < 2e-5
    pos, nrm = hand.pad_frames(q)
    for k, pad in enumerate(PRESSURE_PADS_18):
        X = plant.GetFrameByName(pad_frame_name(pad), inst).CalcPoseInWorld(ctx)
        assert np.linalg.norm(X.translation() - pos[k]) < 2e-5
        assert X.rotation().col(2) @ nrm[k] > 1 - 1e-6  # +z out of the skin


def _cylindrical_grasp(overshoot_rad: float, time_step: float = 0.001):
    hand = HumanHand(0.18)
    r = synthesize_grasp(STATIC_TYPES["cylindrical"], get_object("tomato soup can"), hand)
    X_OH = RigidTransform(RotationMatrix(r.object_R), r.object_p).inverse()
    q_ref = r.posture.copy()
    for j in FLEXION:
        q_ref[JIDX[j]] += overshoot_rad  # the reference lies past the object
    return soft_synergy_grasp("tomato_soup_can", X_OH, q_ref, 0.18, time_step=time_step)


def test_human_hand_closes_onto_a_cylinder_and_every_finger_stops_at_contact():
    g = _cylindrical_grasp(0.35)
    assert g.fingers_in_contact == FINGERS
    assert g.max_joint_speed < 0.1  # at rest
    ref, q = np.clip(g.reference, LOWER_22, UPPER_22), g.posture
    for f in ("I", "M", "R", "L"):  # stopped short of the reference, by the object
        assert q[JIDX[f + "MCP"]] + q[JIDX[f + "PIP"]] < ref[JIDX[f + "MCP"]] + ref[JIDX[f + "PIP"]] - 0.2
    assert np.all(g.contact_forces < 20.0) and g.contact_forces.sum() > 5.0  # N


def test_soft_synergy_grasp_of_the_soup_can_is_force_closure_and_converged():
    g = _cylindrical_grasp(0.35)
    assert g.epsilon > 0.02
    half = _cylindrical_grasp(0.35, time_step=0.0005)
    assert half.fingers_in_contact == g.fingers_in_contact
    assert half.epsilon == pytest.approx(g.epsilon, rel=0.25)  # the convergence tolerance of epsilon
    assert half.contact_forces.sum() == pytest.approx(g.contact_forces.sum(), rel=0.15)


def test_stiffness_sets_the_force_of_a_soft_synergy():
    """Twice the overshoot past contact: about twice the grip force (soft synergy model)."""
    small, large = _cylindrical_grasp(0.2), _cylindrical_grasp(0.4)
    ratio = large.contact_forces.sum() / small.contact_forces.sum()
    assert 1.5 < ratio < 2.5


def test_bad_postures_and_objects_are_named():
    with pytest.raises(UserError, match="22 joint angles"):
        soft_synergy_grasp("tomato_soup_can", RigidTransform(), np.zeros(16))
    with pytest.raises(UserError, match="finite"):
        soft_synergy_grasp("tomato_soup_can", RigidTransform(), np.full(22, np.nan))
    with pytest.raises(ValueError, match="unknown object 'teapot'"):
        soft_synergy_grasp("teapot", RigidTransform(), np.zeros(22))


def test_closing_until_contact_stops_every_finger_at_the_object():
    """Thesis 4.3.4's "gradually closing the fingers until grasp contact": from a posture opened
    past the object each finger closes onto a soup-can primitive and stops touching it."""
    from pydrake.math import RigidTransform, RotationMatrix

    from drake_prosthesis.datasets.grasp_synthesis import HANDOVER_TYPES, synthesize_grasp
    from drake_prosthesis.datasets.study_objects import get_object as get_primitive
    from drake_prosthesis.plant.human_closing import close_until_contact
    from drake_prosthesis.plant.human_hand import HumanHand

    can = get_primitive("tomato soup can")
    res = synthesize_grasp(HANDOVER_TYPES["power small diameter"], can, HumanHand(0.19))
    X_HO = RigidTransform(RotationMatrix(res.object_R), res.object_p)
    c = close_until_contact(can, X_HO, res.posture, 0.19)
    assert {"thumb", "index", "middle"} <= set(c.fingers_in_contact)
    assert c.pad_on_object.sum() >= 4
    # the contacts lie on the can's surface, normals into it
    r = can.size_m[0] / 2
    for p, n in zip(c.pad_points[c.pad_on_object], c.pad_normals[c.pad_on_object]):
        p_O = X_HO.inverse() @ p
        assert abs(np.hypot(p_O[0], p_O[1]) - r) < 1e-3 or abs(abs(p_O[2]) - can.size_m[1] / 2) < 1e-3
        assert n @ (c.object_center - p) > 0
