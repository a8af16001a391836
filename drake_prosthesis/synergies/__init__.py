"""Grasp synergy learning (thesis chapters 3 and 4); no Drake import anywhere here.

Postural synergies (:mod:`.postural`), kinematic and arm synergies (:mod:`.kinematic`), synergy
primitives (:mod:`.vmp`), the posture -> prosthesis motor mapping (:mod:`.prosthesis_mapping`)
and force synergies (:mod:`.force` and its companions). The pipelines that train and evaluate
them on a data set, writing models, figures and metrics, are :mod:`.pipelines` (chapter 3) and
:mod:`.force_pipeline` (chapter 4). torch is imported only when a model that needs it is trained
or loaded.
"""

from drake_prosthesis.synergies.kinematic import ArmSynergies, KinematicSynergies
from drake_prosthesis.synergies.postural import (
    PosturalPCA, SynergyAutoencoder, cross_validate, load_default_model,
    train_test_split_postures,
)
from drake_prosthesis.synergies.prosthesis_mapping import (
    PostureToMotorMapping, posture_to_motor_targets,
)
from drake_prosthesis.synergies.vmp import SynergyPrimitiveLibrary, ViaPointMovementPrimitive

__all__ = [
    "PosturalPCA", "SynergyAutoencoder", "cross_validate", "train_test_split_postures",
    "load_default_model", "KinematicSynergies", "ArmSynergies", "ViaPointMovementPrimitive",
    "SynergyPrimitiveLibrary", "PostureToMotorMapping", "posture_to_motor_targets",
]
