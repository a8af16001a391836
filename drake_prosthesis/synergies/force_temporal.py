"""Temporal force synergies in the static synergy space (thesis 4.3.1).

The static PCA space of 4.2 is retrained on *all* time samples of the demonstrations, so it
represents every force pattern from first contact to stable grasp. Each demonstration becomes a
synergy trajectory s_g(t) (Romero et al. 2013). Per grasp type a Gaussian mixture over
(relative time, synergies) with 5 components, k-means initialised and fitted by EM, gives by
Gaussian Mixture Regression the expectation E_g(t) and variance var_g(t) of Fig. 4.10.

EM and k-means come from scikit-learn (``GaussianMixture(init_params="kmeans")``); conditioning
on time (the regression) from the ``gmr`` library.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

import numpy as np

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.force import (
    N_PADS,
    StaticForceSynergies,
    relative_time_sequences,
)

N_GMM_COMPONENTS = 5
"""Gaussians per grasp type (thesis 4.3.1)."""

MODEL_FORMAT = "drake_prosthesis.temporal_force_synergies/1"


class TemporalForceSynergies:
    """Synergy trajectories in a static PCA space with a per-type GMR over time.

    Parameters
    ----------
    n_synergies : dimension of the static synergy space (thesis: 8).
    n_components : Gaussians per grasp type (thesis: 5).
    n_time : samples per demonstration on the relative-time grid [0, 1]; every demonstration
        contributes equally to the PCA and the mixtures whatever its duration.
    reg_covar : added to the mixtures' covariance diagonals for numerical stability.
    seed : seed of k-means / EM.

    Attributes
    ----------
    pca_ : fitted :class:`StaticForceSynergies` on all time samples.
    grasp_types_ : grasp types with a mixture.
    time_grid_ : (n_time,) relative time of the expectation.
    expectation_ : dict type -> (n_time, k) E_g(t).
    variance_ : dict type -> (n_time, k) var_g(t) (diagonal of the GMR covariance).
    gmm_params_ : dict type -> (priors (c,), means (c, 1+k), covariances (c, 1+k, 1+k)).
    """

    def __init__(
        self,
        n_synergies: int = 8,
        n_components: int = N_GMM_COMPONENTS,
        n_time: int = 50,
        reg_covar: float = 1e-6,
        seed: int = 0,
    ):
        self.n_synergies = n_synergies
        self.n_components = n_components
        self.n_time = n_time
        self.reg_covar = reg_covar
        self.seed = seed

    # -- fitting -------------------------------------------------------------------------------
    def fit(
        self,
        sequences,
        grasp_types: Sequence[str],
        times: Sequence[np.ndarray] | None = None,
    ) -> "TemporalForceSynergies":
        """Fit the PCA on all time samples and one GMR per grasp type.

        Parameters
        ----------
        sequences : (n, T, 18) N array, or list of (T_i, 18) N trials (first contact -> stable).
        grasp_types : (n,) label per demonstration.
        times : optional list of (T_i,) s per trial; default evenly spaced samples.
        """
        from sklearn.mixture import GaussianMixture

        x = relative_time_sequences(sequences, times, self.n_time)
        labels = np.asarray([str(g) for g in grasp_types], dtype=object)
        if labels.shape != (x.shape[0],):
            raise UserError(f"need one grasp type per sequence ({x.shape[0]}), got {labels.size}")
        self.pca_ = StaticForceSynergies(n_synergies=self.n_synergies).fit(x.reshape(-1, N_PADS))
        k = self.pca_.n_synergies_
        traj = self.pca_.transform(x.reshape(-1, N_PADS)).reshape(x.shape[0], self.n_time, k)
        self.time_grid_ = np.linspace(0.0, 1.0, self.n_time)
        self.grasp_types_ = list(dict.fromkeys(labels.tolist()))
        self.gmm_params_, self.expectation_, self.variance_ = {}, {}, {}
        for g in self.grasp_types_:
            s = traj[labels == g].reshape(-1, k)
            tt = np.tile(self.time_grid_, int(np.sum(labels == g)))
            data = np.column_stack([tt, s])
            n_comp = max(1, min(self.n_components, data.shape[0] // (k + 2)))
            gm = GaussianMixture(
                n_components=n_comp, covariance_type="full", init_params="kmeans",
                reg_covar=self.reg_covar, random_state=self.seed, max_iter=100,
            ).fit(data)
            self.gmm_params_[g] = (gm.weights_, gm.means_, gm.covariances_)
            e, v = self._regress(g, self.time_grid_)
            self.expectation_[g], self.variance_[g] = e, v
        self.n_synergies_ = k
        return self

    def _gmm(self, grasp_type: str):
        from gmr import GMM

        priors, means, covs = self.gmm_params_[grasp_type]
        return GMM(n_components=len(priors), priors=priors, means=means, covariances=covs,
                   random_state=self.seed)

    def _regress(self, grasp_type: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        gmm = self._gmm(grasp_type)
        e = np.empty((t.size, self.pca_.n_synergies_))
        v = np.empty_like(e)
        for i, ti in enumerate(t):
            mvn = gmm.condition([0], [ti]).to_mvn()  # mixture moments of p(s | t)
            e[i], v[i] = mvn.mean, np.diag(mvn.covariance)
        return e, np.maximum(v, 0.0)

    # -- use -------------------------------------------------------------------------------------
    def _check_fitted(self) -> None:
        if not hasattr(self, "pca_"):
            raise UserError("TemporalForceSynergies is not fitted; call fit() first")

    def _check_type(self, grasp_type: str) -> None:
        self._check_fitted()
        if grasp_type not in self.gmm_params_:
            raise UserError(
                f"unknown grasp type {grasp_type!r}; known: {', '.join(self.grasp_types_)}"
            )

    def trajectories(self, sequences, times=None) -> np.ndarray:
        """Synergy trajectories s_g(t): -> (n, n_time, k)."""
        self._check_fitted()
        x = relative_time_sequences(sequences, times, self.n_time)
        k = self.pca_.n_synergies_
        return self.pca_.transform(x.reshape(-1, N_PADS)).reshape(x.shape[0], self.n_time, k)

    def reproduce(self, sequences, times=None) -> tuple[np.ndarray, np.ndarray]:
        """Map demonstrations into synergy space and back.

        Returns
        -------
        original : (n, n_time, 18) N on the relative-time grid.
        reproduced : (n, n_time, 18) N.
        """
        x = relative_time_sequences(sequences, times, self.n_time)
        s = self.trajectories(x)
        rec = self.pca_.inverse_transform(s.reshape(-1, s.shape[-1])).reshape(x.shape)
        return x, rec

    def expectation(
        self, grasp_type: str, t: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """GMR expectation and variance of the synergy trajectory of a type.

        Parameters
        ----------
        t : (m,) relative times in [0, 1]; default ``time_grid_``.

        Returns
        -------
        E : (m, k), var : (m, k).
        """
        self._check_type(grasp_type)
        if t is None:
            return self.expectation_[grasp_type].copy(), self.variance_[grasp_type].copy()
        t = np.asarray(t, dtype=float).ravel()
        if not np.all(np.isfinite(t)):
            raise UserError("t contains NaN or infinite values")
        return self._regress(grasp_type, t)

    def generate(
        self,
        grasp_type: str,
        n_samples: int = 1,
        variation: float = 1.0,
        seed: int | None = None,
    ) -> np.ndarray:
        """New temporal force patterns of a grasp type (thesis 4.3.3).

        Each sample is E_g(t) + z * variation * sqrt(var_g(t)) with one z ~ N(0, I_k) per sample,
        a smooth trajectory within the demonstrations' spread; forces are clipped at 0 N.

        Returns
        -------
        (n_samples, n_time, 18) N.
        """
        self._check_type(grasp_type)
        rng = np.random.default_rng(self.seed if seed is None else seed)
        e, v = self.expectation_[grasp_type], self.variance_[grasp_type]
        z = rng.standard_normal((n_samples, 1, e.shape[1]))
        s = e[None] + z * float(variation) * np.sqrt(v)[None]
        f = self.pca_.inverse_transform(s.reshape(-1, e.shape[1]))
        return np.maximum(f, 0.0).reshape(n_samples, self.n_time, N_PADS)

    # -- persistence -----------------------------------------------------------------------------
    def save(self, path: str | Path, metadata: dict | None = None) -> None:
        """Save to an ``.npz`` with a JSON metadata entry (format, hyper-parameters, extra)."""
        self._check_fitted()
        arrays = {
            "pca_mean": self.pca_.mean_,
            "pca_all_components": self.pca_.all_components_,
            "pca_explained_variance": self.pca_.explained_variance_,
            "time_grid": self.time_grid_,
        }
        for i, g in enumerate(self.grasp_types_):
            pri, mu, cov = self.gmm_params_[g]
            arrays[f"g{i}_priors"], arrays[f"g{i}_means"], arrays[f"g{i}_covs"] = pri, mu, cov
            arrays[f"g{i}_E"], arrays[f"g{i}_var"] = self.expectation_[g], self.variance_[g]
        meta = {
            "format": MODEL_FORMAT,
            "hyper_parameters": {
                "n_synergies": self.n_synergies, "n_components": self.n_components,
                "n_time": self.n_time, "reg_covar": self.reg_covar, "seed": self.seed,
            },
            "n_synergies_": self.pca_.n_synergies_,
            "grasp_types": self.grasp_types_,
            **(metadata or {}),
        }
        with open(path, "wb") as fh:
            np.savez(fh, metadata=np.array(json.dumps(meta)), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> "TemporalForceSynergies":
        """Load a model written by :meth:`save`."""
        try:
            z = np.load(path, allow_pickle=False)
            meta = json.loads(str(z["metadata"]))
        except (OSError, KeyError, ValueError) as err:
            raise UserError(f"{path}: not a temporal force synergy model ({err})") from err
        if meta.get("format") != MODEL_FORMAT:
            raise UserError(f"{path}: format {meta.get('format')!r}, expected {MODEL_FORMAT!r}")
        self = cls(**meta["hyper_parameters"])
        pca = StaticForceSynergies(n_synergies=meta["n_synergies_"])
        pca.mean_ = z["pca_mean"]
        pca.all_components_ = z["pca_all_components"]
        pca.explained_variance_ = z["pca_explained_variance"]
        pca.explained_variance_ratio_ = pca.explained_variance_ / pca.explained_variance_.sum()
        pca.cumulative_explained_variance_ = np.cumsum(pca.explained_variance_ratio_)
        pca.n_synergies_ = meta["n_synergies_"]
        pca.components_ = pca.all_components_[: pca.n_synergies_]
        self.pca_ = pca
        self.n_synergies_ = pca.n_synergies_
        self.time_grid_ = z["time_grid"]
        self.grasp_types_ = list(meta["grasp_types"])
        self.gmm_params_, self.expectation_, self.variance_ = {}, {}, {}
        for i, g in enumerate(self.grasp_types_):
            self.gmm_params_[g] = (z[f"g{i}_priors"], z[f"g{i}_means"], z[f"g{i}_covs"])
            self.expectation_[g], self.variance_[g] = z[f"g{i}_E"], z[f"g{i}_var"]
        self.metadata_ = meta
        return self
