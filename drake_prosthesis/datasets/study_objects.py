"""Geometric primitives of the human studies' objects and their signed distance functions.

An object the simulation also models (``drake_prosthesis.plant.objects``, sizes and masses of
``shared/objects.md``) takes its grasp diameter and mass from that model, so each number has
one home; the primitive adds what the model does not say (a handle's length, skin friction).
The other objects' sizes are estimates, and the handover objects' masses are thesis Table 4.1's
(its plate is a lighter one, 87 g, than the simulated YCB plate); the mustard bottle is a 55 mm
cylinder and the strawberry a 44 mm sphere here, the human studies' approximations. The grasp synthesis closes the hand
model onto these shapes, so every posture follows from the object's geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drake_prosthesis.plant.objects import OBJECTS as SIM_OBJECTS


@dataclass(frozen=True)
class ObjectShape:
    """A study object as one geometric primitive.

    Parameters
    ----------
    name : str
        Object name as used in the data files.
    shape : str
        'cylinder' (axis along local z), 'sphere' or 'box'.
    size_m : tuple of float
        cylinder: (diameter, length); sphere: (diameter,); box: (x, y, z) edge lengths; m.
    mass_kg : float
        Mass (empty configuration for containers).
    friction : float
        Skin-object Coulomb friction coefficient (estimated from the surface material).
    grasp_diameter_m : float or None
        The dimension the hand closes on (default: the smallest cross-section dimension).
    """

    name: str
    shape: str
    size_m: tuple[float, ...]
    mass_kg: float
    friction: float = 0.6
    grasp_diameter_m: float | None = None

    @property
    def diameter_m(self) -> float:
        """The object dimension the hand closes on, m."""
        if self.grasp_diameter_m is not None:
            return self.grasp_diameter_m
        return float(self.size_m[0])  # cylinder/sphere diameter, box closing dimension (x)

    def sdf(self, points: np.ndarray) -> np.ndarray:
        """Signed distance ``(...)`` m of ``points (..., 3)`` given in the object frame."""
        p = np.asarray(points, dtype=float)
        if self.shape == "sphere":
            return np.linalg.norm(p, axis=-1) - 0.5 * self.size_m[0]
        if self.shape == "cylinder":
            r, h = 0.5 * self.size_m[0], 0.5 * self.size_m[1]
            d = np.stack([np.hypot(p[..., 0], p[..., 1]) - r, np.abs(p[..., 2]) - h], -1)
        elif self.shape == "box":
            d = np.abs(p) - 0.5 * np.asarray(self.size_m)
        else:
            raise ValueError(f"unknown shape {self.shape!r}")
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=-1)
        return outside + np.minimum(d.max(axis=-1), 0.0)


def _cyl(name, dia_mm, len_mm, g, mu=0.6, grasp=None):
    return ObjectShape(name, "cylinder", (dia_mm / 1e3, len_mm / 1e3), g / 1e3, mu,
                       None if grasp is None else grasp / 1e3)


def _sph(name, dia_mm, g, mu=0.7):
    return ObjectShape(name, "sphere", (dia_mm / 1e3,), g / 1e3, mu)


def _box(name, x_mm, y_mm, z_mm, g, mu=0.6):
    return ObjectShape(name, "box", (x_mm / 1e3, y_mm / 1e3, z_mm / 1e3), g / 1e3, mu)


def _model(name: str):
    """The simulated object of the same name: the one home of its size and mass."""
    return SIM_OBJECTS[name.replace(" ", "_").replace("-", "_")]


def _model_cyl(name, len_mm, mu=0.6):
    """A cylinder of a simulated object: its grasp diameter and mass from the model."""
    m = _model(name)
    return ObjectShape(name, "cylinder", (m.grasp_diameter, len_mm / 1e3), m.mass, mu)


def _model_sph(name, mu=0.7):
    m = _model(name)
    return ObjectShape(name, "sphere", (m.grasp_diameter,), m.mass, mu)


def _model_box(name, x_mm, y_mm, z_mm, mu=0.6):
    return ObjectShape(name, "box", (x_mm / 1e3, y_mm / 1e3, z_mm / 1e3), _model(name).mass, mu)


# One library; the studies pick from it. For boxes the hand closes across local x.
OBJECTS: dict[str, ObjectShape] = {o.name: o for o in [
    # cylinders / handles
    _model_cyl("spoon", 195, 0.5), _model_cyl("pen", 140, 0.5),
    _model_cyl("marker", 130, 0.5), _model_cyl("fizzy tablets", 150, 0.5),
    _model_cyl("screwdriver", 215, 0.6), _model_cyl("hammer", 330, 0.7),
    _model_cyl("banana", 190, 0.6), _model_cyl("broom handle", 400, 0.5),
    _cyl("mustard bottle", 55, 175, 603, 0.5), _cyl("potted meat can", 50, 82, 370, 0.5),
    _model_cyl("tomato soup can", 101, 0.5), _model_cyl("cola bottle", 230, 0.5),
    _model_cyl("chips can", 250, 0.5), _model_cyl("water glass", 120, 0.4),
    _model_cyl("coffee can", 139, 0.5), _cyl("pitcher handle", 28, 110, 178, 0.6),
    _model_cyl("mug", 82, 0.5), _cyl("wine glass stem", 8, 80, 151, 0.4),
    _cyl("champagne glass", 55, 200, 31, 0.4), _cyl("clear plastic cup", 75, 100, 18, 0.5),
    _cyl("red plastic cup", 90, 120, 27, 0.5), _model_cyl("brush", 200, 0.6),
    # disks (short cylinders, grasped on the rim)
    _model_cyl("tuna fish can", 33, 0.5), _model_cyl("jar lid", 15, 0.5),
    _model_cyl("bowl", 53, 0.5), _cyl("plate", 258, 24, 87, 0.4),
    _model_cyl("cd", 1.2, 0.4), _model_cyl("coaster", 5, 0.6),
    _model_cyl("lid large", 12, 0.5), _model_cyl("masking tape", 25, 0.6),
    _model_cyl("shoe polish tin", 20, 0.5), _cyl("frisbee", 230, 25, 110, 0.5),
    # spheres
    _model_sph("golf ball"), _sph("strawberry", 44, 18), _model_sph("plum"),
    _model_sph("lemon"), _model_sph("tennis ball"), _model_sph("pear"),
    _model_sph("orange"), _model_sph("apple"), _model_sph("softball"),
    _sph("mini soccer ball", 140, 150), _model_sph("marble", 0.4),
    # boxes (hand closes across x)
    _model_box("credit card", 0.8, 54, 86, 0.4), _box("key", 2.5, 24, 55, 10, 0.4),
    _box("envelope", 1.0, 110, 220, 15, 0.4), _box("paper sheet", 0.2, 210, 297, 5, 0.3),
    _model_box("dice", 16, 16, 16, 0.5), _model_box("toy block", 30, 30, 30, 0.6),
    _model_box("wood block", 85, 85, 200, 0.6), _box("band-aid package", 20, 95, 75, 30, 0.5),
    _box("rusk box", 40, 110, 90, 225, 0.5), _box("green soup packet", 15, 120, 160, 80, 0.5),
    _box("powdered sugar box", 45, 90, 150, 500, 0.5), _box("pasta box", 45, 140, 220, 46, 0.5),
    _model_box("eraser", 12, 20, 50, 0.7), _box("phone", 9, 70, 145, 180, 0.4),
    _box("book", 30, 150, 220, 400, 0.5), _box("sponge", 25, 70, 110, 15, 0.9),
    _box("ticket", 0.3, 30, 60, 1, 0.4), _box("ruler", 3, 30, 300, 30, 0.4),
    _box("cardboard", 4, 100, 150, 40, 0.6), _box("cracker", 5, 50, 50, 8, 0.6),
    _box("chocolate bar", 10, 80, 160, 100, 0.5),
]}


def get_object(name: str) -> ObjectShape:
    """Look an object up by name; raises ``KeyError`` naming the known objects."""
    try:
        return OBJECTS[name]
    except KeyError:
        raise KeyError(f"unknown object {name!r}; known: {sorted(OBJECTS)}") from None
