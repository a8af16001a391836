"""Object database and human grasp database (thesis 5.3), and posture -> motor mapping (5.2).

See ``docs/grasp_db.md``. Importing this package does not import Drake; building a database
(the prosthesis fingertip paths) does.
"""

from drake_prosthesis.grasp_db.object_database import (
    ObjectDatabase,
    ObjectDatabaseError,
    ObjectEntry,
    default_object_database,
    load_object_database,
)
from drake_prosthesis.grasp_db.human_grasp_db import (
    GraspDatabaseError,
    GraspDatabaseParams,
    HumanGrasp,
    HumanGraspDatabase,
    build_grasp_database,
    default_grasp_database,
    fingertip_trajectory_mapping,
    load_grasp_database,
    pregrasp_segmentation,
    prosthesis_closing_paths,
)

__all__ = [
    "ObjectDatabase", "ObjectDatabaseError", "ObjectEntry", "default_object_database",
    "load_object_database", "GraspDatabaseError", "GraspDatabaseParams", "HumanGrasp",
    "HumanGraspDatabase", "build_grasp_database", "default_grasp_database",
    "fingertip_trajectory_mapping", "load_grasp_database", "pregrasp_segmentation",
    "prosthesis_closing_paths",
]
