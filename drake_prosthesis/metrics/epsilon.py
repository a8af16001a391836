"""Ferrari-Canny grasp quality (the epsilon metric): numpy, and one loop compiled with numba.

The thesis measures grasp quality with the epsilon metric of Ferrari and Canny (1992)
(sections 3.1.4 and 4.3.4): the radius of the largest ball around the origin of wrench space that
fits inside the convex hull of the primitive contact wrenches. With linearised friction cones and the
hull of their *union* (the L1 variant, "sum of normal forces <= 1") it is the smallest distance from
the origin to a facet of that hull, and 0 when the origin is not strictly inside (no force closure).

``ferrari_canny_l1`` does not enumerate the whole 6-D hull (20 contacts x 8 edges = 160 points have
about 16 000 facets). It grows an inner polytope from a simplex with the expanding-polytope method
(as in GJK/EPA collision codes and Zheng's grasp-quality algorithm): repeatedly take the facet of the
inner polytope closest to the origin, ask for the support point of all wrenches in its normal
direction, and stop when no wrench lies beyond that facet; then that facet is a facet of the full
hull and, since the inner polytope lies inside the full hull, it is the closest one. The result is
the exact minimum facet distance, the same number a full Qhull hull gives.

Accuracy: for the hand's grasps (contacts within ~0.2 m of the centre of mass, spread over a few
cm) the two agree to 2e-13 relative (worst of 223 random force-closure grasps), and an independent
reference agreed on 615 random grasps.
The facets of an ill-conditioned set are only as accurate as double precision allows: the error
grows with the ratio of the contacts' distance from the centre of mass to their spread (EPA and
Qhull agree to 1e-6 at a ratio of 2e5 and differ by up to 2x at 2e7), and a result below 1e-11 of
the largest wrench coordinate reads 0. Inputs past ``MAX_OFFSET_TO_SPREAD`` (1e5) or with a torque
scale far from 1 / contact distance (``TORQUE_SCALE_RANGE``) are refused with a ValueError rather
than answered wrongly; so are sets over 32768 primitive wrenches, where the exact fallback would run
for minutes
(``ferrari_canny_l1_qhull``, kept as the reference, for benchmarks, and as the fallback should the
loop ever fail to certify a result).

The loop (``_epa_loop``; for 160 wrenches ~10 insertions for hand-like grasps, ~24 for contacts
spread over an ellipsoid, each replacing ~40 facets by ~80) is compiled with numba on the first call in a process, not at import: ~3.5 s, or ~0.5 s when numba's on-disk
cache already holds it (``__pycache__`` beside this file, else the user-wide numba cache; with
neither writable it compiles in memory each process). After that one call costs ~0.9-1.1 ms for
contacts spread over an ellipsoid and ~0.55 ms for hand-like grasps (one core; a full Qhull hull:
~90 ms); see ``benchmarks/bench_quality.py``.

The thesis' robust variant (3.1.4, after Weisz and Allen 2012) averages epsilon over 50 hand poses
perturbed by +/-10 mm and +/-10 deg: ``robust_epsilon``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.spatial import ConvexHull, QhullError

__all__ = [
    "ROBUST_NUM_SAMPLES",
    "ROBUST_MAX_TRANSLATION_M",
    "ROBUST_MAX_ROTATION_RAD",
    "RobustEpsilon",
    "primitive_wrenches",
    "wrench_hull_epsilon",
    "ferrari_canny_l1",
    "warm_up",
    "ferrari_canny_l1_qhull",
    "robust_epsilon",
    "perturb_grasp",
]

# Thesis 3.1.4: "the mean epsilon-metric is calculated over 50 hand poses with a deviation of
# +/-10 mm and +/-10 deg (Weisz and Allen, 2012)".
ROBUST_NUM_SAMPLES = 50
ROBUST_MAX_TRANSLATION_M = 0.010
ROBUST_MAX_ROTATION_RAD = float(np.deg2rad(10.0))

# Relative tolerance (of the largest wrench coordinate) for "beyond a facet" and for the final
# "no wrench beyond the closest facet" test.
_REL_TOL = 1e-11

# Largest wrench count of the expanding-polytope method (ridge keys pack four indices base M into an
# int64); larger sets go to Qhull.
_MAX_WRENCHES = 1 << 15
# Facet a of the initial simplex omits simplex vertex a.
_SIMPLEX_FACES = np.array([[g for g in range(7) if g != f] for f in range(7)])


@dataclass(frozen=True)
class RobustEpsilon:
    """Epsilon over perturbed hand poses (thesis 3.1.4).

    Attributes
    ----------
    mean : float
        Mean epsilon over the samples (the thesis' robust quality).
    std : float
        Standard deviation over the samples.
    nominal : float
        Epsilon of the unperturbed grasp.
    samples : numpy.ndarray, shape (n_samples,)
        Epsilon of each perturbed grasp.
    """

    mean: float
    std: float
    nominal: float
    samples: np.ndarray


def _validate(points, normals, mu, num_edges, torque_scale):
    points = np.asarray(points, dtype=float)
    normals = np.asarray(normals, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {points.shape}")
    if normals.shape != points.shape:
        raise ValueError(
            f"normals must have the same shape as points {points.shape}, got {normals.shape}"
        )
    if not np.all(np.isfinite(points)):
        raise ValueError("points contain NaN or infinite values")
    if not np.all(np.isfinite(normals)):
        raise ValueError("normals contain NaN or infinite values")
    lengths = np.linalg.norm(normals, axis=1)
    if np.any(lengths < 1e-9):
        raise ValueError("normals contain a zero-length vector")
    if not np.all(np.abs(lengths - 1.0) < 1e-6):
        raise ValueError("normals must be unit vectors (pointing into the object)")
    mu = float(mu)
    if not np.isfinite(mu) or mu < 0.0:
        raise ValueError(f"mu (friction coefficient) must be finite and >= 0, got {mu}")
    if int(num_edges) != num_edges or num_edges < 3:
        raise ValueError(f"num_edges must be an integer >= 3, got {num_edges}")
    if torque_scale is not None:
        torque_scale = float(torque_scale)
        if not np.isfinite(torque_scale) or torque_scale <= 0.0:
            raise ValueError(f"torque_scale must be finite and > 0, got {torque_scale}")
    _check_conditioning(points, torque_scale)
    return points, normals / lengths[:, None], mu, int(num_edges), torque_scale


MAX_OFFSET_TO_SPREAD = 1e5
"""Largest ratio of the contacts' distance from the centre of mass to their spread that epsilon
is computed for: beyond it the hull's facets, and so epsilon, lose their significant digits in
double precision (measured: EPA and Qhull differ by up to 2x at 1e6 m offsets of a 5 cm grasp)."""
TORQUE_SCALE_RANGE = (1e-5, 1e5)
"""Accepted range of ``torque_scale`` x largest contact distance (1 by default): outside it the
torques dwarf the forces or vanish beside them, and the cut at 1e-11 of the largest wrench
coordinate can turn a force-closure grasp into 0."""


def _check_conditioning(points: np.ndarray, torque_scale: float | None) -> None:
    """ValueError for contact sets whose epsilon double precision cannot resolve."""
    if len(points) == 0:
        return
    rmax = float(np.max(np.linalg.norm(points, axis=1)))
    spread = float(np.max(np.linalg.norm(points - points.mean(axis=0), axis=1)))
    if spread > 0.0 and rmax > MAX_OFFSET_TO_SPREAD * spread:
        raise ValueError(f"the contacts lie up to {rmax:.3g} m from the centre of mass but only {spread:.3g} m "
                         f"from their centroid (ratio over {MAX_OFFSET_TO_SPREAD:g}): epsilon is not resolvable "
                         "in double precision; give the points relative to the object's centre of mass")
    if torque_scale is not None and rmax > 0.0:
        lo, hi = TORQUE_SCALE_RANGE
        if not lo <= torque_scale * rmax <= hi:
            raise ValueError(f"torque_scale x largest contact distance is {torque_scale * rmax:.3g}, outside "
                             f"[{lo:g}, {hi:g}]: torques and forces differ too much in size for epsilon to be "
                             "resolved; use about 1 / (contact distance), the default")


def _default_torque_scale(points: np.ndarray) -> float:
    rmax = float(np.max(np.linalg.norm(points, axis=1))) if len(points) else 0.0
    return 1.0 / rmax if rmax > 0.0 else 1.0


_CYC1 = np.array([1, 2, 0])
_CYC2 = np.array([2, 0, 1])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` along the last axis, without its per-call overhead (~10x faster on small arrays)."""
    return a[..., _CYC1] * b[..., _CYC2] - a[..., _CYC2] * b[..., _CYC1]


def _tangent_basis(points: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-contact tangent axes fixed by the grasp itself, so the linearised cones (and epsilon)
    turn with the grasp: t1 along the tangential part of the lever arm p; where p lies on the
    normal line (e.g. the centre of a cube face), along the tangential part of the direction to
    the nearest other contact; a world axis only as the last resort. t2 = n x t1.
    """
    n_c = len(points)
    scale = max(float(np.abs(points).max()), 1e-12)
    ref = points - np.einsum("ij,ij->i", points, normals)[:, None] * normals
    length = np.sqrt(np.einsum("ij,ij->i", ref, ref))
    weak = length <= 1e-9 * scale
    if weak.any():
        if n_c > 1:
            rows = np.flatnonzero(weak)
            diff = points[None, :, :] - points[rows, None, :]  # (len(rows), N, 3)
            diff -= np.einsum("rkj,rj->rk", diff, normals[rows])[:, :, None] * normals[rows, None, :]
            dlen = np.linalg.norm(diff, axis=2)
            dlen[dlen <= 1e-9 * scale] = np.inf  # itself, or a contact straight along the normal
            nearest = np.argmin(dlen, axis=1)
            ok = np.isfinite(dlen[np.arange(len(rows)), nearest])
            ref[rows[ok]] = diff[np.arange(len(rows)), nearest][ok]
            weak[rows[ok]] = False
        if np.any(weak):
            axis = np.zeros((int(weak.sum()), 3))
            axis[np.arange(len(axis)), np.argmin(np.abs(normals[weak]), axis=1)] = 1.0
            ref[weak] = _cross(normals[weak], axis)
        length = np.sqrt(np.einsum("ij,ij->i", ref, ref))
    t1 = ref / length[:, None]
    return t1, _cross(normals, t1)


def _primitive_wrenches(points, normals, mu, num_edges, torque_scale):
    if torque_scale is None:
        torque_scale = _default_torque_scale(points)
    t1, t2 = _tangent_basis(points, normals)
    angles = 2.0 * np.pi * np.arange(num_edges) / num_edges
    # Cone edges of unit normal force: f = n + mu (cos a t1 + sin a t2). The wrench is linear in f,
    # so each contact's edges combine the three basis wrenches [v, s p x v] for v = n, t1, t2.
    frame = np.stack([normals, t1, t2], axis=1)  # (N, 3, 3)
    basis = np.empty((len(points), 3, 6))
    basis[:, :, :3] = frame
    basis[:, :, 3:] = _cross(points[:, None, :], frame)
    basis[:, :, 3:] *= torque_scale
    coef = np.empty((num_edges, 3))
    coef[:, 0] = 1.0
    coef[:, 1] = mu * np.cos(angles)
    coef[:, 2] = mu * np.sin(angles)
    return np.matmul(coef, basis).reshape(-1, 6)


def primitive_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    num_edges: int = 8,
    torque_scale: float | None = None,
) -> np.ndarray:
    """Primitive wrenches of linearised friction cones.

    Parameters
    ----------
    points : array, shape (N, 3)
        Contact points relative to the object's centre of mass, m.
    normals : array, shape (N, 3)
        Unit contact normals pointing into the object.
    mu : float
        Coulomb friction coefficient, >= 0.
    num_edges : int
        Edges per linearised friction cone.
    torque_scale : float, optional
        Factor applied to torques, 1/m. Default 1 / (largest contact distance from the centre of mass).

    Returns
    -------
    numpy.ndarray, shape (N * num_edges, 6)
        Rows ``[f, torque_scale * (p x f)]`` for each cone edge ``f`` of unit normal force.
    """
    return _primitive_wrenches(*_validate(points, normals, mu, num_edges, torque_scale))


def _regular_simplex_directions() -> np.ndarray:
    """Seven unit vectors in R^6 pointing to the vertices of a regular simplex."""
    e = np.eye(7) - 1.0 / 7.0
    basis = np.linalg.svd(e)[2][:6]
    d = e @ basis.T
    return np.ascontiguousarray((d / np.linalg.norm(d, axis=1, keepdims=True)).T)


_SIMPLEX_DIRECTIONS = _regular_simplex_directions()  # (6, 7)


def _support_simplex(w: np.ndarray) -> np.ndarray | None:
    """Support points of w along the vertices of a regular simplex, if they are affinely
    independent with some margin (smallest singular value of their edges > 1e-6 of the largest
    coordinate; then w certainly has rank 6), else None."""
    idx = (w @ _SIMPLEX_DIRECTIONS).argmax(0)
    if len(np.unique(idx)) == 7:
        edges = w[idx[1:]] - w[idx[0]]
        sv = np.linalg.svd(edges, compute_uv=False)
        if sv[-1] > 1e-6 * float(np.abs(w).max()):
            return idx
    return None


def _initial_simplex(w: np.ndarray) -> np.ndarray | None:
    """Seven affinely independent wrenches, or None if w is flat.

    First try the support points along the vertices of a regular simplex (one product, and they
    usually enclose the origin); otherwise pick greedily by largest spread.
    """
    idx = _support_simplex(w)
    if idx is not None:
        return idx
    scale = float(np.abs(w).max())
    d = w - w.mean(axis=0)
    idx = [int(np.argmax(np.einsum("ij,ij->i", d, d)))]
    base = w[idx[0]]
    basis = np.zeros((0, 6))
    r = w - base
    for _ in range(6):
        res = r - (r @ basis.T) @ basis
        n2 = np.einsum("ij,ij->i", res, res)
        j = int(np.argmax(n2))
        if n2[j] <= (1e-9 * scale) ** 2:
            return None
        idx.append(j)
        basis = np.vstack([basis, res[j] / np.sqrt(n2[j])])
    return np.array(idx)


# Status codes of the compiled loop (anything but _OK makes the caller fall back to Qhull).
_OK, _LOST, _NO_CONVERGENCE, _FULL = 0, 1, 2, 3


def _epa_loop(w, simplex, planes0, tol, cap):
    """Expanding-polytope loop (compiled with numba on first use, see ``_epa_kernel``).

    Facet ``f`` of the simplicial inner polytope is row ``f`` of ``plane`` (``[u, -b]``: unit
    outward normal, minus the offset), its 6 vertex indices ``vert[f]`` and ``nbr[f, i]``, the
    facet across the ridge opposite ``vert[f, i]``. Removed facets' slots are reused.

    Returns ``(status, epsilon)``: ``_FULL`` when ``cap`` facet slots do not suffice, any other
    status but ``_OK`` when it could not certify a result.
    """
    m = w.shape[0]
    plane = np.empty((cap, 7))
    vert = np.empty((cap, 6), np.int64)
    nbr = np.empty((cap, 6), np.int64)
    alive = np.zeros(cap, np.bool_)
    stamp = np.zeros(cap, np.int64)  # insertion that last measured the facet's distance
    dist = np.empty(cap)  # that distance
    free = np.empty(cap, np.int64)  # stack of removed slots
    nfree = 0
    top = 7  # slots [0, top) have been used
    for f in range(7):
        for d in range(7):
            plane[f, d] = planes0[f, d]
        c = 0
        for g in range(7):
            if g != f:
                vert[f, c] = simplex[g]
                nbr[f, c] = g  # the facet omitting vertex g lies across the ridge opposite it
                c += 1
        alive[f] = True
    # Work arrays for one insertion.
    stack = np.empty(cap, np.int64)
    h_vis = np.empty(cap, np.int64)  # horizon: visible facet, position of the ridge, hidden facet
    h_pos = np.empty(cap, np.int64)
    h_hid = np.empty(cap, np.int64)
    h_back = np.empty(cap, np.int64)  # position of the ridge in the hidden facet
    new_plane = np.empty((cap, 7))
    new_vert = np.empty((cap, 6), np.int64)
    new_id = np.empty(cap, np.int64)
    h_j = np.empty(cap, np.int64)  # position of the new vertex in the new facet
    size = 1024
    while size < 2 * cap:
        size *= 2
    table_stamp = np.zeros(size, np.int64)  # hash table of ridges, valid where stamp == insertion
    table_key = np.empty(size, np.int64)
    table_ref = np.empty(size, np.int64)  # 6 * new facet + position, -1 once paired
    for it in range(1, m + 2):
        # Facet closest to the origin (largest -b; the origin may lie beyond it).
        k = -1
        best = -np.inf
        for f in range(top):
            if alive[f] and plane[f, 6] > best:
                best = plane[f, 6]
                k = f
        # Support point of all wrenches along its normal.
        j = 0
        hmax = -np.inf
        for i in range(m):
            h = plane[k, 6]
            for d in range(6):
                h += plane[k, d] * w[i, d]
            if h > hmax:
                hmax = h
                j = i
        if hmax <= tol:  # nothing beyond facet k: it is a facet of the full hull, the closest one
            offset = -plane[k, 6]
            return _OK, (offset if offset > tol else 0.0)
        # Facets visible from w_j (connected, from k), and the horizon ridges around them.
        nvis = 0
        kn = 0
        stamp[k] = it
        dist[k] = hmax
        stack[0] = k
        nstack = 1
        while nstack > 0:
            nstack -= 1
            f = stack[nstack]
            free[nfree + nvis] = f  # visible: its slot is freed below
            nvis += 1
            for c in range(6):
                g = nbr[f, c]
                if stamp[g] != it:
                    stamp[g] = it
                    s = plane[g, 6]
                    for d in range(6):
                        s += plane[g, d] * w[j, d]
                    dist[g] = s
                    if s > tol:
                        stack[nstack] = g
                        nstack += 1
                if dist[g] <= tol:
                    if kn == cap:
                        return _FULL, 0.0
                    h_vis[kn] = f
                    h_pos[kn] = c
                    h_hid[kn] = g
                    h_back[kn] = -1
                    for d in range(6):
                        if nbr[g, d] == f:
                            h_back[kn] = d
                    if h_back[kn] < 0:
                        return _LOST, 0.0
                    kn += 1
        if kn == 0:
            return _LOST, 0.0
        # New facet through each horizon ridge and w_j: the combination of the two planes meeting
        # at the ridge that vanishes at w_j (no linear solve).
        for t in range(kn):
            a = h_vis[t]
            b = h_hid[t]
            da = dist[a]
            db = dist[b]
            nn = 0.0
            for d in range(7):
                x = plane[b, d] * da - plane[a, d] * db
                new_plane[t, d] = x
                if d < 6:
                    nn += x * x
            if not nn > 0.0:
                return _LOST, 0.0
            nn = np.sqrt(nn)
            for d in range(7):
                new_plane[t, d] /= nn
            # Its vertices: the ridge's and w_j, kept in ascending order.
            c = h_pos[t]
            p = 0
            pj = 5
            for d in range(6):
                if d != c:
                    u = vert[a, d]
                    if pj == 5 and j < u:
                        pj = p
                        p += 1
                    new_vert[t, p] = u
                    p += 1
            new_vert[t, pj] = j
            h_j[t] = pj
        # The visible facets' data is read; free their slots, then place the new facets.
        for t in range(nfree, nfree + nvis):
            alive[free[t]] = False
        nfree += nvis
        if kn > nfree + cap - top:
            return _FULL, 0.0
        for t in range(kn):
            if nfree > 0:
                nfree -= 1
                f = free[nfree]
            else:
                f = top
                top += 1
            new_id[t] = f
            b = h_hid[t]
            for d in range(7):
                plane[f, d] = new_plane[t, d]
            for d in range(6):
                vert[f, d] = new_vert[t, d]
            nbr[f, h_j[t]] = b
            alive[f] = True
            stamp[f] = it
            dist[f] = 0.0
            nbr[b, h_back[t]] = f  # the hidden facet now borders the new facet across that ridge
        # Neighbours among the new facets: new facet t's ridge opposite vertex i (i != h_j[t])
        # holds w_j and four horizon vertices; key those four (ascending, packed base m: exact) and
        # pair the two new facets with the same key through an open-addressing hash table.
        tsize = 16
        while tsize < 16 * kn:
            tsize *= 2
        if tsize > size:
            return _FULL, 0.0
        mask = tsize - 1
        npair = 0
        for t in range(kn):
            f = new_id[t]
            c = h_j[t]
            for i in range(6):
                if i == c:
                    continue
                key = 0
                for d in range(6):
                    if d != i and d != c:
                        key = key * m + vert[f, d]
                h = (key ^ (key >> 13) ^ (key >> 29) ^ (key >> 43)) & mask  # no overflow
                while True:
                    if table_stamp[h] != it:  # free slot: first facet with this ridge
                        table_stamp[h] = it
                        table_key[h] = key
                        table_ref[h] = 6 * t + i
                        break
                    if table_key[h] == key:  # second facet: link the two
                        r = table_ref[h]
                        if r < 0:  # a third facet on one ridge
                            return _LOST, 0.0
                        table_ref[h] = -1
                        g = new_id[r // 6]
                        nbr[f, i] = g
                        nbr[g, r % 6] = f
                        npair += 1
                        break
                    h = (h + 1) & mask
        if 2 * npair != 5 * kn:  # some ridge has a single facet
            return _LOST, 0.0
    return _NO_CONVERGENCE, 0.0


_KERNEL = None


def _epa_kernel():
    """``_epa_loop`` compiled by numba, built on first use (importing this module compiles nothing).

    Compiled once per process, or loaded from numba's on-disk cache (``__pycache__`` beside this
    file, or the user-wide numba cache when that is not writable); where no cache directory is
    writable it is compiled in memory, silently.
    """
    global _KERNEL
    if _KERNEL is None:
        import numba

        sig = "Tuple((int64, float64))(float64[:, ::1], int64[::1], float64[:, ::1], float64, int64)"
        try:
            _KERNEL = numba.njit(sig, cache=True, nogil=True)(_epa_loop)
        except RuntimeError:  # "cannot cache function ...: no locator available"
            _KERNEL = numba.njit(sig, cache=False, nogil=True)(_epa_loop)
    return _KERNEL


def warm_up() -> None:
    """Compile the expanding-polytope loop now (or load it from numba's cache: ~0.5 s, ~3.5 s
    uncached) instead of on the first epsilon call, e.g. before timing a simulation."""
    _epa_kernel()


def _epa_epsilon(
    w: np.ndarray,
    rel_tol: float = _REL_TOL,
    simplex: np.ndarray | None = None,
    cap: int | None = None,
) -> float:
    """Minimum origin-to-facet distance of conv(w) (0 if the origin is not strictly inside).

    Expanding-polytope method on a simplicial inner polytope (``_epa_loop``, compiled); ``cap``
    facet slots to start with, grown as needed. Raises RuntimeError when it cannot certify a result.
    """
    m = len(w)
    if m > _MAX_WRENCHES:
        raise RuntimeError("too many wrenches for the expanding-polytope method")
    if simplex is None:
        simplex = _initial_simplex(w)
    if simplex is None:  # wrenches do not span 6-D affinely: origin cannot be interior
        return 0.0
    w = np.ascontiguousarray(w, dtype=float)
    simplex = np.sort(np.asarray(simplex, dtype=np.int64))  # vertex rows are kept ascending
    centre = w[simplex].mean(axis=0)
    # Facet planes of the simplex: n . (x - centre) = 1 on each facet, outward since the centre is in.
    n = np.linalg.solve(w[simplex[_SIMPLEX_FACES]] - centre, np.ones((7, 6, 1)))[..., 0]
    norm = np.sqrt(np.einsum("ij,ij->i", n, n))
    planes0 = np.empty((7, 7))
    planes0[:, :6] = n / norm[:, None]
    planes0[:, 6] = -(n @ centre + 1.0) / norm
    tol = rel_tol * float(np.abs(w).max())
    kernel = _epa_kernel()
    cap = 256 + 16 * m if cap is None else int(cap)
    while True:
        status, eps = kernel(w, simplex, planes0, tol, cap)
        if status == _FULL and cap < (1 << 24):
            cap *= 4
            continue
        if status != _OK:
            raise RuntimeError(f"expanding-polytope method failed (status {status})")
        return float(eps)


def _qhull_epsilon(w: np.ndarray) -> float:
    """Reference: full Qhull hull, then the smallest facet offset."""
    try:
        hull = ConvexHull(w)
    except QhullError:  # flat point set: the origin cannot be strictly inside
        return 0.0
    offsets = -hull.equations[:, -1]
    eps = float(offsets.min())
    tol = _REL_TOL * float(np.abs(w).max())
    return eps if eps > tol else 0.0


def wrench_hull_epsilon(wrenches: np.ndarray) -> float:
    """Smallest distance from the origin to a facet of conv(wrenches).

    Parameters
    ----------
    wrenches : array, shape (M, 6)
        Primitive wrenches.

    Returns
    -------
    float
        The distance, or 0.0 when the origin is not strictly inside the hull.
    """
    w = np.asarray(wrenches, dtype=float)
    if w.ndim != 2 or w.shape[1] != 6:
        raise ValueError(f"wrenches must have shape (M, 6), got {w.shape}")
    if not np.all(np.isfinite(w)):
        raise ValueError("wrenches contain NaN or infinite values")
    if len(w) < 7:
        return 0.0
    if len(w) > _MAX_WRENCHES:
        # Qhull's exact hull of that many 6-D points runs for minutes and eats memory.
        raise ValueError(f"{len(w)} primitive wrenches exceed the {_MAX_WRENCHES} the exact method takes; "
                         "use fewer contacts or cone edges (num_edges)")
    # Support points along a regular simplex that are affinely independent prove rank 6; otherwise
    # reject quickly: a wrench set that does not span R^6 cannot contain the origin inside.
    simplex = _support_simplex(w)
    if simplex is None and np.linalg.matrix_rank(w, tol=1e-9 * float(np.abs(w).max())) < 6:
        return 0.0
    try:
        eps = _epa_epsilon(w, simplex=simplex)
    except (RuntimeError, np.linalg.LinAlgError, FloatingPointError):
        eps = float("nan")
    if not np.isfinite(eps):  # defensive: fall back to the full hull
        eps = _qhull_epsilon(w)
    return float(eps)


def _grasp_wrenches(points, normals, mu, num_edges, torque_scale) -> np.ndarray | None:
    """Wrenches whose hull defines epsilon (validated input); None for a grasp without contacts."""
    if len(points) == 0:
        return None
    if mu == 0.0:  # frictionless: each cone collapses to its normal wrench
        num_edges = 1
    return _primitive_wrenches(points, normals, mu, num_edges, torque_scale)


def ferrari_canny_l1(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    num_edges: int = 8,
    torque_scale: float | None = None,
) -> float:
    """L1 Ferrari-Canny epsilon of a grasp (Ferrari and Canny 1992; thesis 3.1.4, 4.3.4).

    Parameters
    ----------
    points : array, shape (N, 3)
        Contact points relative to the object's centre of mass, m.
    normals : array, shape (N, 3)
        Unit contact normals pointing into the object.
    mu : float
        Coulomb friction coefficient, >= 0.
    num_edges : int
        Edges of each linearised friction cone (each of unit normal force).
    torque_scale : float, optional
        Factor applied to torques, 1/m; default 1 / (largest contact distance from the centre of
        mass), which makes the metric independent of object size.

    Returns
    -------
    float
        Radius of the largest origin-centred ball inside the convex hull of the primitive wrenches;
        0.0 when the origin is not strictly inside that hull (no force closure). Never NaN.

    Raises
    ------
    ValueError
        On wrong shapes, NaN or infinite values, non-unit normals, ``mu < 0``, bad ``num_edges``,
        or more than 32768 primitive wrenches (contacts x ``num_edges``).
    """
    w = _grasp_wrenches(*_validate(points, normals, mu, num_edges, torque_scale))
    return 0.0 if w is None else wrench_hull_epsilon(w)


def ferrari_canny_l1_qhull(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    num_edges: int = 8,
    torque_scale: float | None = None,
) -> float:
    """Same as :func:`ferrari_canny_l1` computed from the full Qhull hull (slow reference)."""
    w = _grasp_wrenches(*_validate(points, normals, mu, num_edges, torque_scale))
    return 0.0 if w is None else _qhull_epsilon(w)


def random_rotations(rng: np.random.Generator, n: int, max_angle: float) -> np.ndarray:
    """Rotation matrices with uniform random axis and angle uniform in [0, max_angle]."""
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0.0, max_angle, size=n)
    k = np.zeros((n, 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    k -= k.transpose(0, 2, 1)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)  # Rodrigues


def perturb_grasp(
    points: np.ndarray,
    normals: np.ndarray,
    rotation: np.ndarray,
    translation: np.ndarray,
    pivot: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Move a grasp's contacts rigidly with the hand: ``p' = R (p - c) + c + t``, ``n' = R n``.

    Parameters
    ----------
    points, normals : array, shape (N, 3)
        Contacts relative to the object's centre of mass (m) and unit inward normals.
    rotation : array, shape (3, 3)
        Hand rotation ``R``.
    translation : array, shape (3,)
        Hand translation ``t``, m.
    pivot : array, shape (3,)
        Point ``c`` the hand rotates about (object frame, relative to the centre of mass), m.
    """
    pivot = np.asarray(pivot, dtype=float)
    return (points - pivot) @ rotation.T + pivot + translation, normals @ rotation.T


def robust_epsilon(
    points: np.ndarray,
    normals: np.ndarray,
    mu: float,
    num_edges: int = 8,
    torque_scale: float | None = None,
    *,
    n_samples: int = ROBUST_NUM_SAMPLES,
    max_translation: float = ROBUST_MAX_TRANSLATION_M,
    max_rotation: float = ROBUST_MAX_ROTATION_RAD,
    pivot: np.ndarray | None = None,
    project: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
    rng: np.random.Generator | int | None = None,
) -> RobustEpsilon:
    """Mean epsilon over perturbed hand poses (thesis 3.1.4, after Weisz and Allen 2012).

    Each sample moves the hand's contacts rigidly (:func:`perturb_grasp`): a translation drawn
    uniformly from the cube ``[-max_translation, max_translation]^3`` and a rotation about a
    uniformly random axis by an angle drawn uniformly from ``[0, max_rotation]``, about ``pivot``
    (the hand's reference point; default the centroid of the contacts). ``project``, if given, then
    maps the moved contacts back onto the object surface (returning points and unit inward normals);
    without it the contact normals move with the hand. Note that a rotation about the centre of
    mass alone does not change epsilon, so without ``project`` the rotation acts only through the
    displacement it gives the contacts relative to the centre of mass. The torque scale is that of
    the nominal grasp for every sample, so samples are comparable.

    Parameters
    ----------
    points, normals, mu, num_edges, torque_scale
        As :func:`ferrari_canny_l1`.
    n_samples : int
        Number of perturbed poses (thesis: 50).
    max_translation : float
        Half-width of the translation cube, m (thesis: 0.010).
    max_rotation : float
        Largest rotation angle, rad (thesis: 10 deg).
    pivot : array, shape (3,), optional
        Centre of the hand's rotation relative to the centre of mass, m.
    project : callable, optional
        ``project(points, normals) -> (points, normals)`` onto the object surface.
    rng : numpy.random.Generator or int, optional
        Random generator or seed.

    Returns
    -------
    RobustEpsilon
    """
    points, normals, mu, num_edges, torque_scale = _validate(points, normals, mu, num_edges, torque_scale)
    if int(n_samples) != n_samples or n_samples < 1:
        raise ValueError(f"n_samples must be a positive integer, got {n_samples}")
    if not (np.isfinite(max_translation) and max_translation >= 0.0):
        raise ValueError(f"max_translation must be >= 0 m, got {max_translation}")
    if not (np.isfinite(max_rotation) and 0.0 <= max_rotation <= np.pi):
        raise ValueError(f"max_rotation must be in [0, pi] rad, got {max_rotation}")
    rng = np.random.default_rng(rng)
    if torque_scale is None:
        torque_scale = _default_torque_scale(points)
    if pivot is None:
        pivot = points.mean(axis=0) if len(points) else np.zeros(3)
    nominal = ferrari_canny_l1(points, normals, mu, num_edges, torque_scale)
    rotations = random_rotations(rng, int(n_samples), max_rotation)
    translations = rng.uniform(-max_translation, max_translation, size=(int(n_samples), 3))
    samples = np.empty(int(n_samples))
    for i in range(int(n_samples)):
        p, n = perturb_grasp(points, normals, rotations[i], translations[i], pivot)
        if project is not None:
            p, n = project(p, n)
        samples[i] = ferrari_canny_l1(p, n, mu, num_edges, torque_scale)
    return RobustEpsilon(float(samples.mean()), float(samples.std()), nominal, samples)
