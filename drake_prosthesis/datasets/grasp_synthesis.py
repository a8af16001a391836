"""Grasp synthesis: close the human hand model onto an object primitive.

Each grasp type is a :class:`GraspTemplate`: where the object sits relative to the hand, which
fingers close onto it, the preshape (abduction, thumb opposition) and what the other fingers do.
The final posture then follows from geometry: every finger closes from its preshape and a joint
stops moving once a segment distal to it touches the object surface, while the more distal
joints keep closing until their own segments touch ("autograsp", as in GraspIt!). Hence the
flexion falls as the object diameter grows (thesis Fig. 3.6) without any fitted curve.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_prosthesis.plant.human_hand import (
    CHAINS, FINGERS, JIDX, LOWER_22, PALM_HALF_THICKNESS, UPPER_22, HumanHand,
)
from drake_prosthesis.datasets.study_objects import ObjectShape

_F = {"thumb": "T", "index": "I", "middle": "M", "ring": "R", "little": "L"}


@dataclass(frozen=True)
class GraspTemplate:
    """How one grasp type is formed.

    Parameters
    ----------
    name : str
        Grasp type name.
    placement : str
        'palm' (object against the palm, power grasps), 'disk' (disk axis along the palm
        normal, fingers around the rim), 'fingertip' (object between thumb and finger pads),
        'lateral' (thin object between thumb pad and the side of the curled index) or 'hook'
        (handle under the fingers, no palm contact).
    fingers : tuple of str
        Long fingers that close onto the object.
    thumb : str
        'oppose' (thumb closes onto the object), 'adduct' (thumb closes along the index
        side) or 'extend' (thumb stays out of the grasp).
    thumb_abd_rad : float
        Thumb palmar abduction of the preshape.
    spread_rad : float
        Abduction (spread) of the closing fingers.
    others : float
        Flexion level (0 straight .. 1 fully flexed) of the fingers not in ``fingers``.
    straight : bool
        Closing fingers keep PIP/DIP nearly extended (extension-type grasps).
    x_offset : float
        Shift of the object along the hand's distal axis, fraction of hand length.
    group : str
        Category of thesis Table 3.1 (GRASP taxonomy types) or the study's label.
    """

    name: str
    placement: str
    fingers: tuple[str, ...] = ("index", "middle", "ring", "little")
    thumb: str = "oppose"
    thumb_abd_rad: float = 0.8
    spread_rad: float = 0.05
    others: float = 0.3
    straight: bool = False
    x_offset: float = 0.0
    group: str = ""

    @property
    def is_power(self) -> bool:
        """True for palm-opposition grasps (object held against the palm)."""
        return self.placement in ("palm", "disk")


_ALL = ("index", "middle", "ring", "little")
_T = GraspTemplate
# GRASP taxonomy (Feix et al. 2016) grouped as thesis Table 3.1. Some rare types are
# approximated by the nearest mechanism the model supports (noted beside them).
GRASP_TAXONOMY: dict[str, GraspTemplate] = {t.name: t for t in [
    _T("large diameter", "palm", group="cylindrical"),
    _T("small diameter", "palm", group="cylindrical"),
    _T("medium wrap", "palm", thumb_abd_rad=0.5, x_offset=0.04, group="cylindrical"),
    _T("power disk", "disk", spread_rad=0.2, group="cylindrical"),
    _T("power sphere", "palm", spread_rad=0.25, group="cylindrical"),
    _T("index finger extension", "palm", fingers=("middle", "ring", "little"), others=0.05,
       group="adduction palmar"),
    _T("adducted thumb", "palm", thumb="adduct", thumb_abd_rad=0.15, group="adduction palmar"),
    _T("light tool", "palm", thumb="adduct", thumb_abd_rad=0.3, x_offset=0.05,
       group="adduction palmar"),
    _T("fixed hook", "hook", thumb="extend", thumb_abd_rad=0.2, group="adduction palmar"),
    _T("palmar", "palm", thumb="adduct", thumb_abd_rad=0.2, straight=True,
       group="adduction palmar"),
    _T("ring", "fingertip", fingers=("index",), others=0.5, group="encaging grasp"),
    _T("sphere 3 finger", "palm", fingers=("index", "middle", "ring"), spread_rad=0.25,
       others=0.6, x_offset=0.1, group="encaging grasp"),
    _T("extension type", "fingertip", straight=True, spread_rad=0.15, group="encaging grasp"),
    _T("sphere 4 finger", "palm", spread_rad=0.25, x_offset=0.08, group="encaging grasp"),
    _T("distal type", "fingertip", fingers=("index", "middle"), others=0.6,
       group="encaging grasp"),
    # adduction grip: approximated by a middle-finger pad grasp with the thumb out of the way
    _T("adduction grip", "fingertip", fingers=("index", "middle"), thumb="extend",
       thumb_abd_rad=0.2, others=0.6, group="clamping grasp"),
    _T("tripod variation", "fingertip", fingers=("index", "middle"), spread_rad=0.1,
       others=0.5, group="clamping grasp"),
    _T("lateral", "lateral", thumb="adduct", thumb_abd_rad=0.2, others=0.8, group="lateral"),
    _T("stick", "lateral", thumb="adduct", thumb_abd_rad=0.1, others=0.7, group="lateral"),
    _T("ventral", "lateral", thumb="adduct", thumb_abd_rad=0.3, others=0.85, group="lateral"),
    _T("lateral tripod", "lateral", thumb="adduct", thumb_abd_rad=0.35, others=0.6,
       group="lateral"),
    _T("palmar pinch", "fingertip", fingers=("index",), others=0.25,
       group="pinch/tripod precision multi-finger"),
    _T("tip pinch", "fingertip", fingers=("index",), others=0.45, thumb_abd_rad=0.9,
       group="pinch/tripod precision multi-finger"),
    _T("inferior pincer", "fingertip", fingers=("index",), others=0.3, thumb_abd_rad=0.6,
       group="pinch/tripod precision multi-finger"),
    _T("prismatic 2 finger", "fingertip", fingers=("index", "middle"), others=0.3,
       group="pinch/tripod precision multi-finger"),
    _T("tripod", "fingertip", fingers=("index", "middle"), spread_rad=0.12, others=0.5,
       group="pinch/tripod precision multi-finger"),
    _T("prismatic 3 finger", "fingertip", fingers=("index", "middle", "ring"), others=0.15,
       group="pinch/tripod precision multi-finger"),
    _T("quadpod", "fingertip", fingers=("index", "middle", "ring"), spread_rad=0.15,
       others=0.5, group="pinch/tripod precision multi-finger"),
    _T("prismatic 4 finger", "fingertip", group="pinch/tripod precision multi-finger"),
    _T("precision disk", "fingertip", spread_rad=0.3,
       group="pinch/tripod precision multi-finger"),
    _T("precision sphere", "fingertip", spread_rad=0.25,
       group="pinch/tripod precision multi-finger"),
    _T("writing tripod", "fingertip", fingers=("index", "middle"), others=0.6,
       thumb_abd_rad=0.6, group="writing tripod parallel extension"),
    _T("parallel extension", "fingertip", straight=True, others=0.1,
       group="writing tripod parallel extension"),
]}

#: The five grasp types of the static study (thesis 3.1.2) and their mechanism.
STATIC_TYPES: dict[str, GraspTemplate] = {
    "cylindrical": _T("cylindrical", "palm", group="cylindrical"),
    "spherical": _T("spherical", "palm", spread_rad=0.25, x_offset=0.04, group="spherical"),
    "disk": _T("disk", "disk", spread_rad=0.22, group="disk"),
    "pinch": _T("pinch", "fingertip", fingers=("index", "middle"), spread_rad=0.1,
                others=0.45, group="pinch"),
    "lateral": _T("lateral", "lateral", thumb="adduct", thumb_abd_rad=0.2, others=0.8,
                  group="lateral"),
}

#: The 16 grasp types of the handover study (thesis 4.1.1, Fig. 4.3) -> mechanism.
HANDOVER_TYPES: dict[str, GraspTemplate] = {
    "power small diameter": GRASP_TAXONOMY["small diameter"],
    "tripod": GRASP_TAXONOMY["tripod"],
    "palmar pinch": GRASP_TAXONOMY["palmar pinch"],
    "parallel extension": GRASP_TAXONOMY["parallel extension"],
    "prismatic 3 finger": GRASP_TAXONOMY["prismatic 3 finger"],
    "power disk": GRASP_TAXONOMY["power disk"],
    "lateral": GRASP_TAXONOMY["lateral"],
    "index finger extension": GRASP_TAXONOMY["index finger extension"],
    "medium wrap": GRASP_TAXONOMY["medium wrap"],
    "adduction grip": GRASP_TAXONOMY["adduction grip"],
    "middle palmar pinch": _T("middle palmar pinch", "fingertip", fingers=("middle",),
                              others=0.35),
    "tripod variation": GRASP_TAXONOMY["tripod variation"],
    "power sphere": GRASP_TAXONOMY["power sphere"],
    "power large diameter": GRASP_TAXONOMY["large diameter"],
    "little palmar pinch": _T("little palmar pinch", "fingertip", fingers=("little",),
                              others=0.4, thumb_abd_rad=1.0),
    "fixed hook": GRASP_TAXONOMY["fixed hook"],
}


@dataclass(frozen=True)
class GraspStyle:
    """Subject- and trial-level variation of how a grasp is formed.

    Parameters
    ----------
    spread_gain : float
        Multiplies the template's finger spread.
    thumb_abd_offset_rad : float
        Added to the template's thumb abduction.
    compliance_m : float
        Soft-tissue indentation at contact (fingers close this far into the surface).
    others_offset : float
        Added to the flexion level of the non-grasping fingers.
    dip_ratio : float
        DIP closing target as a fraction of its limit (PIP-DIP coupling of this person).
    offset_m : ndarray, shape (3,)
        Object placement offset in the hand frame, m.
    tilt_rad : float
        Rotation of the object about the hand's distal axis.
    """

    spread_gain: float = 1.0
    thumb_abd_offset_rad: float = 0.0
    compliance_m: float = 0.002
    others_offset: float = 0.0
    dip_ratio: float = 0.8
    offset_m: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tilt_rad: float = 0.0


@dataclass
class GraspResult:
    """Outcome of :func:`synthesize_grasp`.

    Attributes
    ----------
    posture : ndarray, shape (22,)
        Final posture, rad, ``HUMAN_JOINTS_22`` order.
    preshape : ndarray, shape (22,)
        Open preshape the closing started from, rad.
    object_R, object_p : ndarray, shapes (3, 3), (3,)
        Object pose in the hand frame (rotation, position m).
    finger_contact : dict
        Finger -> whether it ended on the object surface.
    """

    posture: np.ndarray
    preshape: np.ndarray
    object_R: np.ndarray
    object_p: np.ndarray
    finger_contact: dict[str, bool]
    placement: str = ""

    def to_object(self, points: np.ndarray) -> np.ndarray:
        """Hand-frame points ``(..., 3)`` expressed in the object frame."""
        return (np.asarray(points) - self.object_p) @ self.object_R


def _chain_joints(finger: str) -> list[str]:
    return [j for j, _, _ in CHAINS[finger].joints]


def _seg_joint(finger: str) -> dict[str, str]:
    return {seg: j for (j, _, _), seg in zip(CHAINS[finger].joints, CHAINS[finger].segments)
            if seg and seg != "MC"}


def _axis_to(v: np.ndarray, axis: int) -> np.ndarray:
    """A rotation whose column ``axis`` is the unit vector v."""
    v = v / np.linalg.norm(v)
    helper = np.array([0.0, 0.0, 1.0]) if abs(v[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    a = np.cross(v, helper)
    a /= np.linalg.norm(a)
    b = np.cross(v, a)
    cols = [None, None, None]
    cols[axis], cols[(axis + 1) % 3], cols[(axis + 2) % 3] = v, a, b
    return np.stack(cols, axis=1)


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


class _Closer:
    """Closes one finger chain onto an object, joint by joint, proximal to distal."""

    def __init__(self, hand: HumanHand, obj: ObjectShape, R: np.ndarray, p: np.ndarray,
                 compliance: float, n_steps: int = 40):
        self.hand, self.obj, self.R, self.p = hand, obj, R, p
        self.compliance, self.n = compliance, n_steps

    def penetration(self, finger: str, Q: np.ndarray) -> tuple[list[str], np.ndarray]:
        names, pts = self.hand.sample_points(finger, Q)
        d = self.obj.sdf((pts - self.p) @ self.R).min(axis=-1)
        return names, d - (self.hand.radius(finger) - self.compliance)

    def close(self, q: np.ndarray, finger: str, targets: dict[str, float]) -> tuple[
            np.ndarray, bool]:
        q = q.copy()
        order = _chain_joints(finger)
        seg_joint = _seg_joint(finger)
        active = [j for j in order if j in targets]
        touched = False
        s = np.linspace(0.0, 1.0, self.n + 1)[1:, None]
        while active:
            idx = [JIDX[j] for j in active]
            start = q[idx]
            goal = np.array([targets[j] for j in active])
            Q = np.repeat(q[None], len(s), axis=0)
            Q[:, idx] = start + s * (goal - start)
            names, pen = self.penetration(finger, Q)
            first_pos = order.index(active[0])
            movable = np.array([order.index(seg_joint[n]) >= first_pos for n in names])
            hit = (pen < 0.0) & movable
            rows = np.flatnonzero(hit.any(axis=1))
            if rows.size == 0:
                q[idx] = goal
                break
            r = rows[0]
            q = Q[r].copy()
            touched = True
            seg = names[int(np.flatnonzero(hit[r])[0])]
            stop_pos = order.index(seg_joint[seg])
            active = [j for j in active if order.index(j) > stop_pos]
        return q, touched


def _finger_targets(f: str, level: float, straight: bool, dip_ratio: float) -> dict[str, float]:
    p = _F[f]
    mcp, pip, dip = (UPPER_22[JIDX[p + k]] for k in ("MCP", "PIP", "DIP"))
    if straight:
        return {p + "MCP": mcp * level, p + "PIP": 0.12 * level, p + "DIP": 0.08 * level}
    return {p + "MCP": mcp * level, p + "PIP": pip * level, p + "DIP": dip * dip_ratio * level}


def _preshape(t: GraspTemplate, st: GraspStyle) -> np.ndarray:
    q = np.zeros(22)
    spread = t.spread_rad * st.spread_gain
    for f, sgn in (("index", 1.0), ("middle", 0.15), ("ring", 0.8), ("little", 1.3)):
        q[JIDX[_F[f] + "Abd"]] = sgn * (spread if f in t.fingers else 0.03)
    if t.placement in ("palm", "disk", "hook"):
        q[JIDX["RCMC"]], q[JIDX["LCMC"]] = UPPER_22[JIDX["RCMC"]] * 0.5, UPPER_22[JIDX["LCMC"]] * 0.5
    q[JIDX["TAbd"]] = t.thumb_abd_rad + st.thumb_abd_offset_rad
    q[JIDX["TCMC"]] = -0.1 if t.thumb == "oppose" else 0.0
    return np.clip(q, LOWER_22, UPPER_22)


def _thumb_targets(t: GraspTemplate) -> dict[str, float]:
    if t.thumb == "extend":
        return {"TCMC": 0.1, "TMCP": 0.1, "TIP": 0.1}
    if t.thumb == "adduct":
        return {"TCMC": 0.9, "TMCP": 0.8, "TIP": 0.7}
    return {"TCMC": UPPER_22[JIDX["TCMC"]], "TMCP": UPPER_22[JIDX["TMCP"]] * 0.9,
            "TIP": UPPER_22[JIDX["TIP"]] * 0.8}


def place_object(t: GraspTemplate, obj: ObjectShape, hand: HumanHand, st: GraspStyle,
                 q_pre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Object pose (R (3, 3), p (3,) m) in the hand frame for a grasp template."""
    L = hand.hand_length_m
    d = obj.diameter_m
    palm_z = -PALM_HALF_THICKNESS * L
    if t.placement in ("palm", "hook"):
        # axis (cylinder z / box z) across the hand, closing dimension (box x) along the palm
        # normal; tilted like a real power grasp.
        R = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])  # z->y, x->z
        R = _rz(np.deg2rad(-12.0)) @ _rx(st.tilt_rad) @ R
        if t.placement == "palm":
            p = np.array([(0.40 + t.x_offset) * L, -0.03 * L, palm_z - 0.5 * d - 0.001])
        else:  # hook: under the middle phalanges, clear of the palm
            p = np.array([(0.70 + t.x_offset) * L, -0.03 * L,
                          -hand.radius("middle") - 0.5 * d - 0.002])
    elif t.placement == "disk":
        R = _rx(st.tilt_rad)  # disk axis along the palm normal
        h = obj.size_m[1] if obj.shape == "cylinder" else obj.size_m[2]
        p = np.array([(0.36 + t.x_offset) * L, -0.01 * L, palm_z - 0.5 * h - 0.001])
    elif t.placement == "fingertip":
        q_ref = q_pre.copy()
        for f in t.fingers:
            for k, v in _finger_targets(f, 0.5, t.straight, 0.8).items():
                q_ref[JIDX[k]] = v
        q_ref[JIDX["TCMC"]], q_ref[JIDX["TMCP"]], q_ref[JIDX["TIP"]] = 0.35, 0.3, 0.25
        tips = hand.fingertips(q_ref)
        ftip = tips[[FINGERS.index(f) for f in t.fingers]].mean(axis=0)
        u = ftip - tips[0]
        p = 0.5 * (ftip + tips[0]) + np.array([t.x_offset * L, 0.0, 0.0])
        if obj.shape == "cylinder":
            ax = np.array([0.0, 1.0, 0.0]) - u * (u[1] / (u @ u))
            R = _axis_to(ax, 2)
        else:
            R = _axis_to(u, 0)
        R = R @ _rx(st.tilt_rad)
        # move away from the palm until the open preshape is clear of the object
        for _ in range(60):
            if _clearance(hand, obj, R, p, q_pre) > 0.0:
                break
            p = p + np.array([0.0, 0.0, -0.003])
    elif t.placement == "lateral":
        segs = {s: (Rs, ps, ls) for s, Rs, ps, ls in hand.segment_frames("index", q_pre)}
        Rs, ps, ls = segs["MP"]
        side = Rs[:, 1]  # radial side of the index middle phalanx
        # thin dimension (box x / cylinder diameter) along the side normal
        R = _axis_to(side, 0) if obj.shape == "box" else _axis_to(Rs[:, 0], 2)
        p = ps + Rs[:, 0] * 0.5 * ls + side * (hand.radius("index") + 0.5 * d - 0.0005)
        if obj.shape == "box":  # the plate sticks out radially and distally
            p = p + Rs[:, 0] * 0.01
    else:
        raise ValueError(f"unknown placement {t.placement!r}")
    return R, p + st.offset_m


def _rz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _clearance(hand: HumanHand, obj: ObjectShape, R: np.ndarray, p: np.ndarray,
               q: np.ndarray) -> float:
    worst = np.inf
    for f in FINGERS:
        _, pts = hand.sample_points(f, q)
        worst = min(worst, float((obj.sdf((pts - p) @ R) - hand.radius(f)).min()))
    L = hand.hand_length_m
    gx, gy = np.meshgrid(np.linspace(0.05, 0.42, 6) * L, np.linspace(-0.12, 0.1, 5) * L)
    palm = np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, -PALM_HALF_THICKNESS * L)], -1)
    return min(worst, float(obj.sdf((palm - p) @ R).min()))


def synthesize_grasp(template: GraspTemplate, obj: ObjectShape, hand: HumanHand,
                     style: GraspStyle | None = None) -> GraspResult:
    """Close the hand onto an object with one grasp type.

    Parameters
    ----------
    template : GraspTemplate
        The grasp type (see :data:`STATIC_TYPES`, :data:`GRASP_TAXONOMY`,
        :data:`HANDOVER_TYPES`).
    obj : ObjectShape
        The object primitive.
    hand : HumanHand
        The subject's hand (its length scales every segment).
    style : GraspStyle, optional
        Subject/trial variation.

    Returns
    -------
    GraspResult
        Final posture (22,) rad within the joint limits, preshape, object pose.
    """
    st = style or GraspStyle()
    t = template
    q_pre = _preshape(t, st)
    if t.placement == "lateral":  # fingers curl first, the object then rests on the index side
        for f in _ALL:
            lvl = np.clip(t.others + st.others_offset, 0.0, 0.95)
            for k, v in _finger_targets(f, lvl, False, st.dip_ratio).items():
                q_pre[JIDX[k]] = v
    R, p = place_object(t, obj, hand, st, q_pre)
    closer = _Closer(hand, obj, R, p, st.compliance_m)
    q = q_pre.copy()
    contact: dict[str, bool] = {}
    for f in _ALL:
        if t.placement == "lateral":
            contact[f] = False
            continue
        if f in t.fingers:
            targets = _finger_targets(f, 1.0, t.straight, st.dip_ratio)
        else:
            lvl = float(np.clip(t.others + st.others_offset, 0.0, 0.95))
            targets = _finger_targets(f, lvl, False, st.dip_ratio)
        q, contact[f] = closer.close(q, f, targets)
        if f not in t.fingers:
            contact[f] = False
    if t.thumb == "extend":
        for k, v in _thumb_targets(t).items():
            q[JIDX[k]] = v
        contact["thumb"] = False
    else:
        q, contact["thumb"] = closer.close(q, "thumb", _thumb_targets(t))
    q = np.clip(q, LOWER_22, UPPER_22)
    return GraspResult(q, q_pre, R, p, contact, t.placement)


def pad_contacts(result: GraspResult, obj: ObjectShape, hand: HumanHand,
                 tolerance_m: float = 0.004) -> tuple[np.ndarray, np.ndarray]:
    """Which of the 18 pads carry load in a synthesized grasp.

    A phalanx pad is loaded when its phalanx touches the object (within ``tolerance_m``) or,
    for curled fingers, when it presses against the palm (the finger-palm contacts the thesis
    notes for lateral grasps, 4.1.2). A palm pad is loaded when the object is within
    ``tolerance_m`` of it.

    Returns
    -------
    touching : ndarray of bool, shape (18,)
    closeness : ndarray, shape (18,)
        In [0, 1]; 1 = pressed in by at least the subject's compliance. Object contacts only.
    """
    L = hand.hand_length_m
    touching = np.zeros(18, bool)
    close = np.zeros(18)
    palm_z = -PALM_HALF_THICKNESS * L
    k = 0
    for f in FINGERS:
        names, pts = hand.sample_points(f, result.posture)
        d = obj.sdf(result.to_object(pts)).min(axis=-1) - hand.radius(f)
        for seg in (("DP", "PP") if f == "thumb" else ("DP", "MP", "PP")):
            j = names.index(seg)
            if d[j] < tolerance_m:
                touching[k] = True
                close[k] = float(np.clip(1.0 - d[j] / tolerance_m, 0.0, 1.0))
            elif f != "thumb" and seg != "PP":  # a curled fingertip pressing on the palm
                seg_pts = pts[j]
                on_palm = ((seg_pts[:, 2] - hand.radius(f) < palm_z + 0.002)
                           & (seg_pts[:, 0] < 0.34 * L) & (seg_pts[:, 0] > 0.05 * L)
                           & (np.abs(seg_pts[:, 1] + 0.01 * L) < 0.14 * L))
                touching[k] = bool(on_palm.any())
            k += 1
    pos, _ = hand.pad_frames(result.posture)
    d_palm = obj.sdf(result.to_object(pos[14:]))
    touching[14:] = d_palm < tolerance_m
    close[14:] = np.clip(1.0 - d_palm / tolerance_m, 0.0, 1.0) * touching[14:]
    if result.placement == "lateral":  # the object rests on the radial side of the index
        touching[[2, 3]] = True
        close[[2, 3]] = np.maximum(close[[2, 3]], 0.8)
    return touching, close
