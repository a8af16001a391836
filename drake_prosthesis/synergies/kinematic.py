"""Kinematic grasp synergies and arm synergies (thesis 3.2).

* :class:`KinematicSynergies` -- a PCA over every hand posture of every grasp trajectory
  (22 MMM joints, time disregarded; Romero et al., 2013). Transforming a trajectory posture by
  posture gives its *kinematic synergy trajectory*. The thesis keeps 6 synergies (80 % variance).
* :class:`ArmSynergies` -- a PCA over the 7-D hand pose ``[x, y, z, qw, qx, qy, qz]``, positions
  taken relative to each trajectory's start and both positions and quaternions normalised to the
  range observed in the data (thesis 3.2.1, 3.2.3); 3 synergies.

Reproduction errors are reported as percentages of each dimension's range over the data set, as
in thesis Fig. 3.17b / 3.19.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from drake_prosthesis.errors import UserError

#: Numbers from the thesis (3.2.4, 3.3.3), printed beside ours; they are for the human study.
THESIS_KINEMATIC = {
    "n_synergies_80": 6, "n_synergies_90": 8, "reproduction_error_pct_6": 1.9,
    "primitive_error_pct": 3.08, "synergy_error_pct": 1.86,
}
THESIS_ARM = {"variance_2": 0.816, "n_synergies_80": 2, "n_synergies_90": 4,
              "reproduction_error_pct_3": 2.6}


def _stack(trajectories, n_dims: int, name: str) -> tuple[np.ndarray, list[int]]:
    """Accept an (N, d) array or a sequence of (T_i, d) arrays; return the stack and lengths."""
    if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
        trajectories = [trajectories]
    arrays = []
    for i, a in enumerate(trajectories):
        a = np.asarray(a, dtype=float)
        if a.ndim != 2 or a.shape[1] != n_dims:
            raise UserError(f"{name} {i} must have shape (n_steps, {n_dims}); got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise UserError(f"{name} {i} contains NaN or infinite values")
        arrays.append(a)
    if not arrays or sum(len(a) for a in arrays) < 2:
        raise UserError(f"need at least 2 {name} samples")
    return np.concatenate(arrays), [len(a) for a in arrays]


def _split(X: np.ndarray, lengths: Sequence[int]) -> list[np.ndarray]:
    return np.split(X, np.cumsum(lengths)[:-1])


def n_components_for(explained_variance_ratio, fraction: float) -> int:
    """Smallest number of components whose cumulative explained variance reaches ``fraction``."""
    cum = np.cumsum(explained_variance_ratio)
    return int(min(np.searchsorted(cum, fraction - 1e-12) + 1, len(cum)))


class _RangePCA:
    """PCA on data normalised by its range; errors reported in % of the range."""

    n_dims: int = 0
    name = "posture"

    def __init__(self, n_synergies: int):
        self.n_synergies = n_synergies

    def _prepare(self, trajectories) -> tuple[np.ndarray, list[int]]:
        return _stack(trajectories, self.n_dims, self.name)

    def fit(self, trajectories) -> "_RangePCA":
        """Fit on a sequence of (T_i, n_dims) trajectories (or one (N, n_dims) array)."""
        from sklearn.decomposition import PCA

        X, _ = self._prepare(trajectories)
        if not 1 <= self.n_synergies <= min(X.shape):
            raise UserError(f"n_synergies must be in [1, {min(X.shape)}]; got {self.n_synergies}")
        self.data_min_ = X.min(axis=0)
        self.data_range_ = X.max(axis=0) - X.min(axis=0)
        self.scale_ = np.where(self.data_range_ > 1e-12, self.data_range_, 1.0)
        full = PCA().fit(self._normalise(X))
        self.full_explained_variance_ratio_ = full.explained_variance_ratio_
        self.pca_ = PCA(n_components=self.n_synergies).fit(self._normalise(X))
        self.explained_variance_ratio_ = self.pca_.explained_variance_ratio_
        self.components_ = self.pca_.components_
        self.n_samples_ = len(X)
        return self

    def _normalise(self, X):
        return (X - self.data_min_) / self.scale_

    def _check(self):
        if not hasattr(self, "pca_"):
            raise UserError(f"{type(self).__name__} is not fitted; call fit() first")

    def n_synergies_for(self, fraction: float) -> int:
        """Synergies needed to explain ``fraction`` of the variance (e.g. 0.8, 0.9)."""
        self._check()
        return n_components_for(self.full_explained_variance_ratio_, fraction)

    def transform(self, X) -> np.ndarray:
        """Samples (N, n_dims) -> synergies (N, n_synergies)."""
        self._check()
        X, _ = self._prepare(X)
        return self.pca_.transform(self._normalise(X))

    def inverse_transform(self, S) -> np.ndarray:
        """Synergies (N, n_synergies) -> samples (N, n_dims) in the normalised space * range
        (i.e. back in the input units, positions relative to the trajectory start)."""
        self._check()
        S = np.asarray(S, dtype=float)
        if S.ndim != 2 or S.shape[1] != self.n_synergies:
            raise UserError(f"synergies must have shape (N, {self.n_synergies}); got {S.shape}")
        return self.pca_.inverse_transform(S) * self.scale_ + self.data_min_

    def transform_trajectories(self, trajectories) -> list[np.ndarray]:
        """Each (T_i, n_dims) trajectory -> its synergy trajectory (T_i, n_synergies)."""
        self._check()
        X, lengths = self._prepare(trajectories)
        return _split(self.pca_.transform(self._normalise(X)), lengths)

    def reproduction_error_pct(self, trajectories) -> np.ndarray:
        """Mean absolute reproduction error per dimension in % of its range, shape (n_dims,)."""
        self._check()
        X, _ = self._prepare(trajectories)
        Xn = self._normalise(X)
        rec = self.pca_.inverse_transform(self.pca_.transform(Xn))
        return 100.0 * np.mean(np.abs(rec - Xn), axis=0)


class KinematicSynergies(_RangePCA):
    """Kinematic grasp synergies: PCA over all postures of all trajectories (thesis 3.2.2).

    Parameters
    ----------
    n_synergies : synergies kept (6 in the thesis)
    n_joints : joints per posture (22 MMM joints)

    Notes
    -----
    Joint angles are normalised by their range over the data before the PCA, so every joint
    counts alike and errors read as % of the joint's range (thesis Fig. 3.19).
    """

    name = "joint trajectory"

    def __init__(self, n_synergies: int = 6, n_joints: int = 22):
        super().__init__(n_synergies)
        self.n_joints = n_joints
        self.n_dims = n_joints


class ArmSynergies(_RangePCA):
    """Arm synergies: PCA over the normalised 7-D hand pose (thesis 3.2.1).

    Parameters
    ----------
    n_synergies : synergies kept (3 in the thesis)
    relative_to_start : express each trajectory's positions relative to its first sample
        (thesis 3.2.3); ``transform`` of a single (N, 7) array then treats it as one trajectory

    Notes
    -----
    Quaternions are put on one hemisphere (``q`` and ``-q`` are the same rotation) before the
    PCA, by flipping every quaternion whose dot product with the data's first is negative.
    """

    name = "hand pose trajectory"
    n_dims = 7

    def __init__(self, n_synergies: int = 3, relative_to_start: bool = True):
        super().__init__(n_synergies)
        self.relative_to_start = relative_to_start

    def _prepare(self, trajectories):
        if isinstance(trajectories, np.ndarray) and trajectories.ndim == 2:
            trajectories = [trajectories]
        X, lengths = _stack(trajectories, 7, self.name)
        parts = _split(X.copy(), lengths)
        q_ref = getattr(self, "q_reference_", None)
        if q_ref is None:
            q_ref = parts[0][0, 3:] / np.linalg.norm(parts[0][0, 3:])
        for p in parts:
            norm = np.linalg.norm(p[:, 3:], axis=1, keepdims=True)
            if np.any(norm < 1e-9):
                raise UserError("hand pose quaternions must be non-zero [qw, qx, qy, qz]")
            p[:, 3:] /= norm
            p[np.sum(p[:, 3:] * q_ref, axis=1) < 0, 3:] *= -1.0
            if self.relative_to_start:
                p[:, :3] -= p[0, :3]
        return np.concatenate(parts), lengths

    def fit(self, trajectories) -> "ArmSynergies":
        """Fit on (T_i, 7) hand pose trajectories [x, y, z m, qw, qx, qy, qz]."""
        self.q_reference_ = None
        X0 = trajectories[0] if not (isinstance(trajectories, np.ndarray)
                                     and trajectories.ndim == 2) else trajectories
        q0 = np.asarray(X0, dtype=float)[0, 3:]
        if np.linalg.norm(q0) < 1e-9:
            raise UserError("hand pose quaternions must be non-zero [qw, qx, qy, qz]")
        self.q_reference_ = q0 / np.linalg.norm(q0)
        super().fit(trajectories)
        return self

    def reproduction_error_position_orientation_pct(self, trajectories) -> dict[str, float]:
        """Mean reproduction error (% of range) of position (x, y, z) and orientation (q)."""
        err = self.reproduction_error_pct(trajectories)
        return {"position": float(err[:3].mean()), "orientation": float(err[3:].mean()),
                "overall": float(err.mean())}

    def approach_structure(self, trajectories, approach: Sequence[str]) -> dict:
        """How the final hand poses separate by approach direction in arm synergy space.

        Returns the final-pose synergy mean per approach, the distance between the means as a
        fraction of the synergy-space size (bounding-box diagonal of all synergy samples), and
        the silhouette score of the final poses labelled by approach (1 = perfectly separated).
        """
        from sklearn.metrics import silhouette_score

        labels = np.asarray(approach).astype(str)
        trajs = self.transform_trajectories(trajectories)
        if len(trajs) != len(labels):
            raise UserError(f"need one approach label per trajectory; got {len(labels)} for "
                            f"{len(trajs)}")
        finals = np.stack([s[-1] for s in trajs])
        allS = np.concatenate(trajs)
        size = float(np.linalg.norm(allS.max(axis=0) - allS.min(axis=0)))
        classes = sorted(set(labels))
        means = {c: finals[labels == c].mean(axis=0) for c in classes}
        out = {"final_mean": {c: m.tolist() for c, m in means.items()},
               "synergy_space_size": size}
        if len(classes) == 2:
            out["mean_distance_fraction"] = float(
                np.linalg.norm(means[classes[0]] - means[classes[1]]) / size)
        if 2 <= len(classes) < len(finals):
            out["silhouette"] = float(silhouette_score(finals, labels))
        return out
