"""Grasp force analysis and static force synergies (thesis chapter 4.1.2 and 4.2).

Works on plain numpy arrays of the 18 normal forces measured by the pressure pads of the
handover study (thesis Fig. 4.1), in the pad order of thesis Table 4.2:

* :func:`contact_patterns` / :func:`contact_pattern_table` - binary contact labels (> 1 N) and the
  per-grasp-type layout of Table 4.2;
* :func:`pearson_correlation` - the 18 x 18 Pearson correlation matrix of Fig. 4.4;
* :class:`StaticForceSynergies` - PCA over stable grasp forces, ``k`` for 90 % variance (Fig. 4.5),
  mean synergy values per grasp type (Fig. 4.7);
* :func:`discriminability_index` - how much grasp-type information the forces transmit, in the
  spirit of Santello et al.'s (1998) sensorimotor efficiency index (thesis 4.2.2); defined in
  ``docs/force_synergies.md``.

No Drake import here: this is learning code.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.kinematic import n_components_for

N_PADS = 18
"""Number of pressure pads (thesis Fig. 4.1)."""

CONTACT_THRESHOLD_N = 1.0
"""A pad with a normal force above this is a grasp contact (thesis 4.1.2)."""

def pad_names() -> list[str]:
    """The 18 pad names in Table 4.2 order (``drake_prosthesis.datasets.PRESSURE_PADS_18``)."""
    from drake_prosthesis.plant.human_hand import PRESSURE_PADS_18

    return list(PRESSURE_PADS_18)


# The thesis' published numbers for chapter 4, one place (printed beside ours in reports).
THESIS_VALUES: dict = {
    "static_pca_n_synergies_90pct": 8,  # Fig. 4.5
    "pcc_index_pp_palm_distal": 0.84,  # 4.1.2
    "pcc_middle_pp_palm_distal": 0.86,  # 4.1.2
    "discriminability_percent": 93.9,  # 4.2.2
    "static_reproduction_error_n": 0.32,  # 4.3.4
    "static_reproduction_error_percent": 0.98,
    "dynamic_reproduction_error_n": 0.65,
    "dynamic_reproduction_error_percent": 1.99,
    "max_grasp_force_n": 32.4,
    "epsilon_generated": 0.338,  # Fig. 4.19
    "epsilon_demonstrated": 0.337,
    "n_grasps": 466,  # 4.1.1
    "n_grasp_types": 16,
}

# Thesis Table 4.2: pads in contact (> 1 N) per grasp type, as indices into the Table 4.2 order.
THESIS_TABLE_4_2: dict[str, list[int]] = {
    "power small diameter": [0, 2, 3, 4, 5, 6, 8, 9, 10, 11],
    "tripod": [0, 2, 3, 5],
    "parallel extension": [0, 2, 3, 5, 8],
    "palmar pinch": [0, 2],
    "prismatic 3 finger": [0, 2, 3, 5, 8],
    "power disk": [0, 2, 5, 8],
    "lateral": [0, 2, 3, 7, 9, 10],
}


def normalize_grasp_type(name: str) -> str:
    """Canonical spelling of a grasp-type name: lower case, words separated by single spaces.

    ``"Power_Small_Diameter"`` and ``"power small diameter"`` compare equal after this.
    """
    return " ".join(str(name).replace("_", " ").replace("-", " ").lower().split())


def check_forces(forces: np.ndarray, name: str = "forces", ndim: int = 2) -> np.ndarray:
    """Validate a force array whose last axis is the 18 pads; return it as float64.

    Raises
    ------
    UserError
        On the wrong number of dimensions, a last axis other than 18, or NaN / inf values.
    """
    arr = np.asarray(forces, dtype=float)
    if arr.ndim != ndim:
        raise UserError(
            f"{name} must have {ndim} dimensions (..., {N_PADS} pads), got shape {arr.shape}"
        )
    if arr.shape[-1] != N_PADS:
        raise UserError(
            f"{name} must have {N_PADS} pad forces on its last axis, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        bad = int(np.count_nonzero(~np.isfinite(arr)))
        raise UserError(f"{name} contains {bad} NaN or infinite values")
    return arr


def _check_labels(labels: Sequence[str], n: int, name: str = "grasp_types") -> np.ndarray:
    arr = np.asarray([str(x) for x in labels], dtype=object)
    if arr.shape != (n,):
        raise UserError(f"{name} must have one label per grasp ({n}), got {arr.shape[0]}")
    return arr


# ----------------------------------------------------------------------------------------------
# Time handling shared by the temporal and dynamic synergies.


def resample_relative_time(
    times: np.ndarray, forces: np.ndarray, n_time: int = 50
) -> np.ndarray:
    """Resample one trial to ``n_time`` samples evenly spaced in relative grasp time [0, 1].

    Parameters
    ----------
    times : (T,) s, increasing; first contact at ``times[0]``, stable grasp at ``times[-1]``.
    forces : (T, 18) N.
    n_time : number of output samples.

    Returns
    -------
    (n_time, 18) N, linearly interpolated.
    """
    f = check_forces(forces, "trial forces")
    t = np.asarray(times, dtype=float)
    if t.shape != (f.shape[0],):
        raise UserError(f"trial times must have shape ({f.shape[0]},), got {t.shape}")
    if f.shape[0] < 2 or not np.all(np.diff(t) > 0):
        raise UserError("trial times must be strictly increasing with at least 2 samples")
    u = (t - t[0]) / (t[-1] - t[0])
    grid = np.linspace(0.0, 1.0, int(n_time))
    return np.stack([np.interp(grid, u, f[:, j]) for j in range(N_PADS)], axis=1)


def relative_time_sequences(
    sequences, times: Sequence[np.ndarray] | None = None, n_time: int = 50
) -> np.ndarray:
    """Stack trials on a common relative-time grid.

    Parameters
    ----------
    sequences : (n, T, 18) N array, or list of (T_i, 18) N trials.
    times : optional list of (T_i,) s; default evenly spaced samples per trial.
    n_time : samples of the output grid over relative time [0, 1].

    Returns
    -------
    (n, n_time, 18) N.
    """
    if isinstance(sequences, np.ndarray) and sequences.ndim == 3 and times is None:
        arr = check_forces(sequences, "sequences", ndim=3)
        if arr.shape[1] == n_time:
            return arr
        grid = np.linspace(0.0, 1.0, arr.shape[1])
        return np.stack([resample_relative_time(grid, a, n_time) for a in arr])
    seqs = list(sequences)
    if not seqs:
        raise UserError("no force sequences given")
    if times is not None and len(times) != len(seqs):
        raise UserError(f"got {len(times)} time vectors for {len(seqs)} sequences")
    out = []
    for i, s in enumerate(seqs):
        f = check_forces(s, f"sequence {i}")
        t = np.linspace(0.0, 1.0, f.shape[0]) if times is None else times[i]
        out.append(resample_relative_time(t, f, n_time))
    return np.stack(out)


def stable_grasp_forces(sequences: Sequence[np.ndarray], tail_fraction: float = 0.05) -> np.ndarray:
    """Static (stable) grasp forces: the mean of the last ``tail_fraction`` of each trial.

    Parameters
    ----------
    sequences : list of (T_i, 18) N, each from first contact to stable grasp.

    Returns
    -------
    (n_trials, 18) N.
    """
    out = []
    for i, seq in enumerate(sequences):
        f = check_forces(seq, f"trial {i} forces")
        n_tail = max(1, int(round(tail_fraction * f.shape[0])))
        out.append(f[-n_tail:].mean(axis=0))
    return np.asarray(out).reshape(-1, N_PADS)


# ----------------------------------------------------------------------------------------------
# 4.1.2 contact patterns and correlations


def contact_patterns(forces: np.ndarray, threshold_n: float = CONTACT_THRESHOLD_N) -> np.ndarray:
    """Binary grasp contacts: ``forces > threshold_n`` (thesis 4.1.2: 1 N).

    Parameters
    ----------
    forces : (n, 18) N.

    Returns
    -------
    (n, 18) bool.
    """
    return check_forces(forces) > float(threshold_n)


@dataclass
class ContactPatternTable:
    """Per-grasp-type contact pattern laid out like thesis Table 4.2.

    Attributes
    ----------
    grasp_types : column names.
    pads : row names (18).
    contact : (18, n_types) bool, pad in contact for the type.
    frequency : (18, n_types) fraction of that type's grasps in which the pad is in contact.
    counts : number of grasps per type.
    """

    grasp_types: list[str]
    pads: list[str]
    contact: np.ndarray
    frequency: np.ndarray
    counts: list[int]

    def to_text(self) -> str:
        """Plain-text table: a bullet for contact, ``o`` for none, like Table 4.2."""
        width = max(len(p) for p in self.pads) + 2
        cols = [t if len(t) <= 12 else t[:12] for t in self.grasp_types]
        lines = [" " * width + " ".join(f"{c:>12}" for c in cols)]
        for i, pad in enumerate(self.pads):
            marks = " ".join(
                f"{'•' if self.contact[i, j] else 'o':>12}" for j in range(len(cols))
            )
            lines.append(f"{pad:<{width}}{marks}")
        lines.append(" " * width + " ".join(f"{'n=' + str(c):>12}" for c in self.counts))
        return "\n".join(lines)

    def agreement_with_thesis(self) -> dict[str, float]:
        """Fraction of the 18 pads whose label matches thesis Table 4.2, per shared grasp type."""
        out = {}
        for j, name in enumerate(self.grasp_types):
            key = normalize_grasp_type(name)
            if key in THESIS_TABLE_4_2:
                ref = np.zeros(N_PADS, dtype=bool)
                ref[THESIS_TABLE_4_2[key]] = True
                out[name] = float(np.mean(ref == self.contact[:, j]))
        return out


def contact_pattern_table(
    forces: np.ndarray,
    grasp_types: Sequence[str],
    threshold_n: float = CONTACT_THRESHOLD_N,
    min_fraction: float = 0.5,
    types: Sequence[str] | None = None,
) -> ContactPatternTable:
    """Contact pattern of each grasp type (thesis Table 4.2).

    A pad counts as a contact of a grasp type when it exceeds ``threshold_n`` in at least
    ``min_fraction`` of that type's static grasps (majority vote).

    Parameters
    ----------
    forces : (n, 18) N static grasp forces.
    grasp_types : (n,) label per grasp.
    types : columns to show, default all types in order of first appearance.
    """
    contacts = contact_patterns(forces, threshold_n)
    labels = _check_labels(grasp_types, contacts.shape[0])
    if types is None:
        types = list(dict.fromkeys(labels.tolist()))
    freq = np.zeros((N_PADS, len(types)))
    counts = []
    for j, t in enumerate(types):
        mask = labels == t
        if not np.any(mask):
            raise UserError(f"grasp type {t!r} has no grasps in the data")
        freq[:, j] = contacts[mask].mean(axis=0)
        counts.append(int(mask.sum()))
    return ContactPatternTable(
        grasp_types=list(types), pads=pad_names(), contact=freq >= min_fraction,
        frequency=freq, counts=counts,
    )


def pearson_correlation(forces: np.ndarray) -> np.ndarray:
    """Pearson correlation coefficient between the 18 pads over all grasps (thesis Fig. 4.4).

    Parameters
    ----------
    forces : (n, 18) N, n >= 2.

    Returns
    -------
    (18, 18) PCC in [-1, 1]. Rows/columns of a pad whose force never varies are NaN
    (correlation is undefined there), except the diagonal which is 1.
    """
    f = check_forces(forces)
    if f.shape[0] < 2:
        raise UserError("Pearson correlation needs at least 2 grasps")
    centered = f - f.mean(axis=0)
    std = np.sqrt((centered**2).sum(axis=0))
    with np.errstate(invalid="ignore", divide="ignore"):
        pcc = (centered.T @ centered) / np.outer(std, std)
    pcc = np.clip(pcc, -1.0, 1.0)
    np.fill_diagonal(pcc, 1.0)
    return pcc


# ----------------------------------------------------------------------------------------------
# 4.2 static force synergies


class StaticForceSynergies:
    """Linear force synergies: PCA over the 18 normal forces of stable grasps (thesis Eq. 4.1).

    Parameters
    ----------
    n_synergies : number of synergies kept; ``None`` picks the smallest k whose cumulative
        explained variance reaches ``variance_threshold`` (thesis: k = 8 for 90 %).
    variance_threshold : fraction of variance for automatic k.

    Attributes
    ----------
    mean_ : (18,) N, mean force pattern.
    components_ : (k, 18) synergy directions W (rows orthonormal).
    explained_variance_ratio_ : (18,) per component, all 18 components.
    cumulative_explained_variance_ : (18,) cumulative, the curve of Fig. 4.5.
    n_synergies_ : k used by ``transform``.
    """

    def __init__(self, n_synergies: int | None = None, variance_threshold: float = 0.9):
        self.n_synergies = n_synergies
        self.variance_threshold = variance_threshold

    def fit(self, forces: np.ndarray, y=None) -> "StaticForceSynergies":
        """Fit the synergy space on (n, 18) N forces (n >= 2)."""
        f = check_forces(forces)
        if f.shape[0] < 2:
            raise UserError("static force synergies need at least 2 grasps")
        if not 0.0 < self.variance_threshold <= 1.0:
            raise UserError(f"variance_threshold must be in (0, 1], got {self.variance_threshold}")
        self.mean_ = f.mean(axis=0)
        centered = f - self.mean_
        # Eigen-decomposition of the 18 x 18 covariance: cheap for any number of samples.
        evals, evecs = np.linalg.eigh(centered.T @ centered / (f.shape[0] - 1))
        order = np.argsort(evals)[::-1]
        var = np.clip(evals[order], 0.0, None)
        vt = evecs[:, order].T
        total = var.sum()
        if total <= 0:
            raise UserError("all force patterns are identical; there is no variance to explain")
        self.explained_variance_ = var
        self.explained_variance_ratio_ = var / total
        self.cumulative_explained_variance_ = np.cumsum(self.explained_variance_ratio_)
        # Deterministic sign: the largest-magnitude weight of each synergy is positive.
        signs = np.sign(vt[np.arange(N_PADS), np.argmax(np.abs(vt), axis=1)])
        signs[signs == 0] = 1.0
        self.all_components_ = vt * signs[:, None]
        if self.n_synergies is None:
            k = n_components_for(self.explained_variance_ratio_, self.variance_threshold)
        else:
            k = int(self.n_synergies)
            if not 1 <= k <= N_PADS:
                raise UserError(f"n_synergies must be in 1..{N_PADS}, got {k}")
        self.n_synergies_ = k
        self.components_ = self.all_components_[: self.n_synergies_]
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "components_"):
            raise UserError("StaticForceSynergies is not fitted; call fit() first")

    def n_for_variance(self, fraction: float) -> int:
        """Smallest number of synergies explaining at least ``fraction`` of the variance."""
        self._check_fitted()
        return n_components_for(self.explained_variance_ratio_, fraction)

    def transform(self, forces: np.ndarray) -> np.ndarray:
        """Synergy values s = W (f - mean): (n, 18) N -> (n, k)."""
        self._check_fitted()
        return (check_forces(forces) - self.mean_) @ self.components_.T

    def fit_transform(self, forces: np.ndarray, y=None) -> np.ndarray:
        return self.fit(forces).transform(forces)

    def inverse_transform(self, synergies: np.ndarray) -> np.ndarray:
        """Force patterns from synergy values: (n, k) -> (n, 18) N."""
        self._check_fitted()
        s = np.asarray(synergies, dtype=float)
        if s.ndim != 2 or s.shape[1] != self.n_synergies_:
            raise UserError(
                f"synergies must have shape (n, {self.n_synergies_}), got {s.shape}"
            )
        if not np.all(np.isfinite(s)):
            raise UserError("synergies contain NaN or infinite values")
        return s @ self.components_ + self.mean_

    def mean_synergies_by_type(
        self, forces: np.ndarray, grasp_types: Sequence[str], normalize: bool = True
    ) -> dict[str, np.ndarray]:
        """Mean synergy vector per grasp type (thesis Fig. 4.7).

        With ``normalize`` each synergy is divided by its largest absolute per-type mean, so
        values lie in [-1, 1] as in Fig. 4.7 (there 1.00 for palmar pinch in synergy 1).

        Returns
        -------
        dict grasp type -> (k,) synergy values.
        """
        s = self.transform(forces)
        labels = _check_labels(grasp_types, s.shape[0])
        types = list(dict.fromkeys(labels.tolist()))
        means = np.array([s[labels == t].mean(axis=0) for t in types])
        if normalize:
            scale = np.abs(means).max(axis=0)
            scale[scale == 0] = 1.0
            means = means / scale
        return {t: means[i] for i, t in enumerate(types)}


# ----------------------------------------------------------------------------------------------
# 4.2.2 grasp-type discriminability


@dataclass
class DiscriminabilityResult:
    """Grasp-type information transmitted by the force patterns.

    Attributes
    ----------
    percent : transmitted information as % of the label entropy (thesis value: 93.9 %).
    transmitted_bits : mutual information between true and predicted type, bits.
    max_bits : entropy of the true grasp-type labels, bits.
    accuracy : cross-validated classification accuracy.
    confusion : (n_types, n_types) counts, rows true, columns predicted.
    grasp_types : row/column names.
    """

    percent: float
    transmitted_bits: float
    max_bits: float
    accuracy: float
    confusion: np.ndarray
    grasp_types: list[str] = field(default_factory=list)


def transmitted_information(confusion: np.ndarray) -> tuple[float, float]:
    """Mutual information (bits) of a confusion matrix and the entropy of its rows' labels.

    ``I = sum_ij p_ij log2(p_ij / (p_i p_j))``, ``H = -sum_i p_i log2 p_i``.
    """
    c = np.asarray(confusion, dtype=float)
    if c.ndim != 2 or c.shape[0] != c.shape[1] or c.sum() <= 0 or np.any(c < 0):
        raise UserError("confusion matrix must be square, non-negative and non-empty")
    p = c / c.sum()
    pi, pj = p.sum(axis=1), p.sum(axis=0)
    nz = p > 0
    mi = float(np.sum(p[nz] * np.log2(p[nz] / np.outer(pi, pj)[nz])))
    h = float(-np.sum(pi[pi > 0] * np.log2(pi[pi > 0])))
    return max(mi, 0.0), h


def discriminability_index(
    forces: np.ndarray,
    grasp_types: Sequence[str],
    min_grasps_per_type: int = 10,
    n_folds: int = 5,
    seed: int = 0,
) -> DiscriminabilityResult:
    """How well static contact forces discriminate grasp types (thesis 4.2.2).

    Following Santello et al. (1998), a linear discriminant classifier predicts the grasp type
    from the 18 forces (stratified ``n_folds`` cross-validation); the information transmitted
    by the resulting confusion matrix is expressed as a percentage of the grasp-type entropy
    (100 %: every grasp classified correctly; 0 %: predictions independent of the type).
    Grasp types with fewer than ``min_grasps_per_type`` grasps are left out.

    Parameters
    ----------
    forces : (n, 18) N static grasp forces.
    grasp_types : (n,) labels.
    """
    from sklearn.discriminant_analysis import LinearDiscriminantAnalysis
    from sklearn.metrics import confusion_matrix
    from sklearn.model_selection import StratifiedKFold, cross_val_predict

    f = check_forces(forces)
    labels = _check_labels(grasp_types, f.shape[0])
    types, counts = np.unique(labels, return_counts=True)
    keep_types = [t for t, c in zip(types, counts) if c >= min_grasps_per_type]
    if len(keep_types) < 2:
        raise UserError(
            f"discriminability needs at least 2 grasp types with >= {min_grasps_per_type} grasps"
        )
    mask = np.isin(labels, keep_types)
    x, y = f[mask], labels[mask].astype(str)
    folds = min(n_folds, min(int(c) for t, c in zip(types, counts) if t in keep_types))
    cv = StratifiedKFold(n_splits=max(folds, 2), shuffle=True, random_state=seed)
    clf = LinearDiscriminantAnalysis(solver="lsqr", shrinkage="auto")
    pred = cross_val_predict(clf, x, y, cv=cv)
    conf = confusion_matrix(y, pred, labels=keep_types)
    mi, h = transmitted_information(conf)
    return DiscriminabilityResult(
        percent=100.0 * mi / h if h > 0 else 0.0, transmitted_bits=mi, max_bits=h,
        accuracy=float(np.mean(pred == y)), confusion=conf, grasp_types=list(keep_types),
    )
