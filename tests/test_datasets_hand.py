import numpy as np
import pytest

from drake_prosthesis.datasets import (
    GLOVE_JOINTS_16, HUMAN_JOINTS_22, PRESSURE_PADS_18, HumanHand, OBJECTS, STATIC_TYPES,
    glove_from_human, human_from_glove, pad_contacts, pad_frames, synthesize_grasp,
)
from drake_prosthesis.plant.human_hand import LOWER_22, UPPER_22


def test_names_and_sizes():
    assert len(HUMAN_JOINTS_22) == len(set(HUMAN_JOINTS_22)) == 22
    assert len(GLOVE_JOINTS_16) == 16
    assert len(PRESSURE_PADS_18) == 18
    assert PRESSURE_PADS_18[0] == "thumb DP" and PRESSURE_PADS_18[-1] == "palm proximal"


@pytest.mark.parametrize("length", [0.16, 0.19, 0.22])
def test_flat_hand_middle_tip_is_hand_length(length):
    tips = HumanHand(length).fingertips(np.zeros(22))
    assert tips.shape == (5, 3)
    assert np.linalg.norm(tips[2]) == pytest.approx(length, rel=1e-6)
    # all flat fingertips lie in the palm plane, distal of the wrist
    assert np.all(tips[1:, 0] > 0.6 * length)


def test_flexion_moves_fingertip_palmar():
    q = np.zeros(22)
    q[HUMAN_JOINTS_22.index("IMCP")] = 1.0
    tip = HumanHand(0.19).fingertips(q)[1]
    assert tip[2] < -0.05  # towards the palm side (-z)


def test_pad_frames_shapes_and_normals():
    pos, nrm = pad_frames(np.zeros(22), 0.19)
    assert pos.shape == nrm.shape == (18, 3)
    assert np.allclose(np.linalg.norm(nrm, axis=1), 1.0)
    # flat hand: finger and palm pads face palmar
    assert np.all(nrm[2:, 2] < -0.99)
    batch = pad_frames(np.zeros((4, 22)), 0.19)[0]
    assert batch.shape == (4, 18, 3)


def test_glove_mapping_roundtrip_on_measured_joints():
    rng = np.random.default_rng(0)
    q = rng.uniform(LOWER_22, UPPER_22)
    g = glove_from_human(q)
    assert g.shape == (16,)
    back = human_from_glove(g)
    for name in ["TCMC", "TAbd", "IMCP", "IPIP", "LMCP", "LPIP", "LCMC"]:
        assert back[HUMAN_JOINTS_22.index(name)] == pytest.approx(q[HUMAN_JOINTS_22.index(name)])


def test_bad_hand_length_rejected():
    with pytest.raises(ValueError, match="hand_length_m"):
        HumanHand(190.0)  # mm by mistake


def test_grasp_stops_on_surface_and_respects_limits():
    hand = HumanHand(0.19)
    for gt, name in [("cylindrical", "tomato soup can"), ("pinch", "toy block")]:
        obj = OBJECTS[name]
        res = synthesize_grasp(STATIC_TYPES[gt], obj, hand)
        assert np.all(res.posture >= LOWER_22 - 1e-9) and np.all(res.posture <= UPPER_22 + 1e-9)
        assert res.finger_contact["thumb"] and res.finger_contact["index"]
        # no phalanx ends deep inside the object
        for f in ["thumb", "index", "middle"]:
            _, pts = hand.sample_points(f, res.posture)
            d = obj.sdf(res.to_object(pts)) - hand.radius(f)
            assert d.min() > -0.006


def test_power_grasps_touch_more_pads_than_precision():
    hand = HumanHand(0.19)
    power = pad_contacts(synthesize_grasp(STATIC_TYPES["cylindrical"], OBJECTS["banana"], hand),
                         OBJECTS["banana"], hand)[0].sum()
    precision = pad_contacts(synthesize_grasp(STATIC_TYPES["pinch"], OBJECTS["dice"], hand),
                             OBJECTS["dice"], hand)[0].sum()
    assert power >= precision + 4
