"""Human demonstration data: a parametric human hand, synthetic versions of the thesis' four
studies, and loaders for real recordings. No Drake import here (numpy/scipy only).

Everything generated here is synthetic (``metadata["synthetic"] is True``); it is a stand-in
for the thesis' recordings, not a reproduction of them. See ``docs/datasets.md``.
"""

from drake_prosthesis.datasets.data import (
    STATIC_GRASP_TYPES, ForceTrial, HandoverForceData, KinematicGraspData, KinematicTrial,
    ProsthesisDemo, ProsthesisDemoData, StaticGraspData,
)
from drake_prosthesis.datasets.grasp_synthesis import (
    GRASP_TAXONOMY, HANDOVER_TYPES, STATIC_TYPES, GraspResult, GraspStyle, GraspTemplate,
    pad_contacts, synthesize_grasp,
)
from drake_prosthesis.plant.human_hand import (
    FINGERS, GLOVE_FROM_HUMAN, GLOVE_JOINTS_16, HUMAN_FROM_GLOVE, HUMAN_JOINTS_22,
    JOINT_LIMITS, PRESSURE_PADS_18, HumanHand, glove_from_human, human_from_glove, pad_frames,
)
from drake_prosthesis.datasets.io import DataFormatError, load, save
from drake_prosthesis.datasets.study_objects import OBJECTS, ObjectShape, get_object
from drake_prosthesis.datasets.static_study import STATIC_OBJECTS, generate_static_study

__all__ = [
    "HUMAN_JOINTS_22", "GLOVE_JOINTS_16", "PRESSURE_PADS_18", "FINGERS", "JOINT_LIMITS",
    "GLOVE_FROM_HUMAN", "HUMAN_FROM_GLOVE", "glove_from_human", "human_from_glove",
    "HumanHand", "pad_frames",
    "StaticGraspData", "KinematicGraspData", "KinematicTrial", "HandoverForceData",
    "ForceTrial", "ProsthesisDemoData", "ProsthesisDemo", "STATIC_GRASP_TYPES",
    "GraspTemplate", "GraspStyle", "GraspResult", "synthesize_grasp", "pad_contacts",
    "STATIC_TYPES", "GRASP_TAXONOMY", "HANDOVER_TYPES", "OBJECTS", "ObjectShape", "get_object",
    "generate_static_study", "STATIC_OBJECTS",
    "save", "load", "DataFormatError",
]

from drake_prosthesis.datasets.handover_study import generate_handover_study  # noqa: E402
from drake_prosthesis.datasets.kinematic_study import generate_kinematic_study  # noqa: E402
from drake_prosthesis.datasets.prosthesis_demos import generate_prosthesis_demos  # noqa: E402
from drake_prosthesis.datasets.glove import GloveCalibration, load_cyberglove_csv  # noqa: E402

__all__ += ["generate_kinematic_study", "generate_handover_study", "generate_prosthesis_demos",
            "GloveCalibration", "load_cyberglove_csv"]
