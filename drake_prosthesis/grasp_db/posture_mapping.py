"""Direct posture control (thesis 5.2): a 16-joint grasp posture as prosthesis motor targets.

The mapping itself (thumb motor from the mean relative closure of thumb CMC, MCP and IP; finger
motor from the mean of the MCP and PIP joints of the four fingers; abduction and palm arch
discarded) lives in :mod:`drake_prosthesis.synergies.prosthesis_mapping` (no Drake). This
module turns it into what the simulation executes: a ``hand_command`` (3,) for the station,
whose cascaded PI-position / P-velocity motor control approaches the static target, or a
one-step :class:`~drake_prosthesis.grasp_db.human_grasp_db.HumanGrasp` that the
:class:`~drake_prosthesis.systems.trajectory_source.SynergyTrajectorySource` plays (closing
straight to the target, then the object's constant grasp force).
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.grasp_db.human_grasp_db import HumanGrasp
from drake_prosthesis.synergies.prosthesis_mapping import (
    PostureToMotorMapping,
    posture_to_motor_targets,
)

__all__ = ["PostureToMotorMapping", "posture_to_hand_command", "grasp_from_posture"]


def posture_to_hand_command(posture, wrist_angle: float = 0.0,
                            mapping: PostureToMotorMapping | None = None) -> np.ndarray:
    """``hand_command`` (3,) [thumb closure, finger closure, wrist rad] of one posture.

    posture : (16,) rad in ``GLOVE_JOINTS_16`` order (or ``mapping.joint_names``).
    """
    thumb, fingers = posture_to_motor_targets(posture, mapping)
    return np.array([thumb, fingers, float(wrist_angle)])


def grasp_from_posture(posture, object_name: str, approach: str = "side",
                       wrist_angle: float = 0.0, duration: float = 0.01,
                       mapping: PostureToMotorMapping | None = None) -> HumanGrasp:
    """A database-style grasp that steps to the posture's motor targets (t_seg = 0).

    The step is executed by the motors' cascaded control at their capped velocity; with
    ``duration`` > the default the command instead ramps linearly to the target.
    """
    cmd = posture_to_hand_command(posture, wrist_angle, mapping)
    times = np.array([0.0, float(duration)])
    g = HumanGrasp(object_name, approach, times, np.array([0.0, cmd[0]]),
                   np.array([0.0, cmd[1]]), np.array([0.0, cmd[2]]), t_seg=0.0,
                   segmentation_rule="posture", n_demonstrations=0)
    g.validate()
    return g
