"""Posture -> prosthesis motor mapping (thesis 5.2)."""

import numpy as np
import pytest

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.prosthesis_mapping import (
    PostureToMotorMapping, posture_to_motor_targets)

NAMES = ["TCMC", "TAbd", "TMCP", "TIP", "IMCP", "IPIP", "MMCP", "MPIP", "RMCP", "RPIP",
         "LMCP", "LPIP", "IMAbd", "MRAbd", "RLAbd", "PalmArch"]
ROM = {j: (0.0, 1.0) for j in NAMES}


def test_thumb_and_finger_motor_are_means_of_relative_closure():
    m = PostureToMotorMapping(joint_names=NAMES, range_of_motion=ROM)
    p = np.zeros(16)
    p[[0, 2, 3]] = [0.3, 0.6, 0.9]          # thumb CMC, MCP, IP
    p[4:12] = np.linspace(0.1, 0.8, 8)       # finger MCP / PIP
    p[[1, 12, 13, 14, 15]] = 5.0             # abductions and palm arch are ignored
    thumb, fingers = posture_to_motor_targets(p, m)
    assert thumb == pytest.approx(0.6)
    assert fingers == pytest.approx(0.45)


def test_range_of_motion_and_clipping():
    rom = dict(ROM, TCMC=(0.0, 2.0), TMCP=(0.0, 2.0), TIP=(0.0, 2.0))
    m = PostureToMotorMapping(joint_names=NAMES, range_of_motion=rom)
    P = np.zeros((2, 16))
    P[0, [0, 2, 3]] = 1.0    # half of a 2 rad range
    P[1, :] = -1.0           # hyperextended: clipped to open
    out = m.motor_targets(P)
    assert out.shape == (2, 2)
    assert out[0, 0] == pytest.approx(0.5) and np.allclose(out[1], 0.0)


def test_default_mapping_uses_the_glove_joint_order():
    m = PostureToMotorMapping()
    open_hand = np.zeros(16)
    assert posture_to_motor_targets(open_hand, m) == (0.0, 0.0)
    fist = np.full(16, np.radians(170))
    assert posture_to_motor_targets(fist, m) == (1.0, 1.0)


def test_errors():
    with pytest.raises(UserError, match="lack 'TIP'"):
        PostureToMotorMapping(joint_names=[n for n in NAMES if n != "TIP"], range_of_motion=ROM)
    with pytest.raises(UserError, match=r"shape \(N, 16\)"):
        PostureToMotorMapping(joint_names=NAMES, range_of_motion=ROM).motor_targets(np.zeros(5))
