"""Geometric primitives of the study objects and their signed distance functions.

Sizes and masses follow ``shared/objects.md`` (YCB values where marked there, estimates
otherwise) and thesis Table 4.1 for the handover objects. The grasp synthesis closes the hand
model onto these shapes, so every posture follows from the object's geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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


# One library; the studies pick from it. For boxes the hand closes across local x.
OBJECTS: dict[str, ObjectShape] = {o.name: o for o in [
    # cylinders / handles
    _cyl("spoon", 12, 195, 30, 0.5), _cyl("pen", 10, 140, 16, 0.5),
    _cyl("marker", 18, 130, 20, 0.5), _cyl("fizzy tablets", 30, 150, 90, 0.5),
    _cyl("screwdriver", 31, 215, 159, 0.6), _cyl("hammer", 30, 330, 796, 0.7),
    _cyl("banana", 36, 190, 66, 0.6), _cyl("broom handle", 25, 400, 250, 0.5),
    _cyl("mustard bottle", 55, 175, 603, 0.5), _cyl("potted meat can", 50, 82, 370, 0.5),
    _cyl("tomato soup can", 66, 101, 349, 0.5), _cyl("cola bottle", 65, 230, 450, 0.5),
    _cyl("chips can", 75, 250, 205, 0.5), _cyl("water glass", 75, 120, 200, 0.4),
    _cyl("coffee can", 102, 139, 414, 0.5), _cyl("pitcher handle", 28, 110, 178, 0.6),
    _cyl("mug", 80, 82, 118, 0.5), _cyl("wine glass stem", 8, 80, 151, 0.4),
    _cyl("champagne glass", 55, 200, 31, 0.4), _cyl("clear plastic cup", 75, 100, 18, 0.5),
    _cyl("red plastic cup", 90, 120, 27, 0.5), _cyl("brush", 40, 200, 75, 0.6),
    # disks (short cylinders, grasped on the rim)
    _cyl("tuna fish can", 85, 33, 171, 0.5), _cyl("jar lid", 70, 15, 20, 0.5),
    _cyl("bowl", 159, 53, 147, 0.5), _cyl("plate", 258, 24, 87, 0.4),
    _cyl("cd", 120, 1.2, 16, 0.4), _cyl("coaster", 95, 5, 25, 0.6),
    _cyl("lid large", 110, 12, 40, 0.5), _cyl("masking tape", 55, 25, 50, 0.6),
    _cyl("shoe polish tin", 60, 20, 60, 0.5), _cyl("frisbee", 230, 25, 110, 0.5),
    # spheres
    _sph("golf ball", 43, 46), _sph("strawberry", 44, 18), _sph("plum", 52, 25),
    _sph("lemon", 54, 29), _sph("tennis ball", 65, 58), _sph("pear", 66, 49),
    _sph("orange", 73, 47), _sph("apple", 75, 68), _sph("softball", 96, 138),
    _sph("mini soccer ball", 140, 150), _sph("marble", 16, 5, 0.4),
    # boxes (hand closes across x)
    _box("credit card", 0.8, 54, 86, 5, 0.4), _box("key", 2.5, 24, 55, 10, 0.4),
    _box("envelope", 1.0, 110, 220, 15, 0.4), _box("paper sheet", 0.2, 210, 297, 5, 0.3),
    _box("dice", 16, 16, 16, 5, 0.5), _box("toy block", 30, 30, 30, 25, 0.6),
    _box("wood block", 85, 85, 200, 729, 0.6), _box("band-aid package", 20, 95, 75, 30, 0.5),
    _box("rusk box", 40, 110, 90, 225, 0.5), _box("green soup packet", 15, 120, 160, 80, 0.5),
    _box("powdered sugar box", 45, 90, 150, 500, 0.5), _box("pasta box", 45, 140, 220, 46, 0.5),
    _box("eraser", 12, 20, 50, 20, 0.7), _box("phone", 9, 70, 145, 180, 0.4),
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
