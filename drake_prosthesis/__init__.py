"""drake_prosthesis: a myoelectric prosthetic hand under semi-autonomous control, in Drake.

Subpackages: ``systems`` (Drake LeafSystems), ``synergies`` (learning, no Drake import),
``grasp_db`` (object and human grasp databases), ``datasets`` (human demonstration data),
``study`` (virtual user studies).
"""

__version__ = "0.1.0"
