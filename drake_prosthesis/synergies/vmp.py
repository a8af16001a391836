"""Via-Point Movement Primitives and the library of synergy primitives (thesis 3.3).

A VMP (Zhou et al., 2019) writes a trajectory over the phase ``x = t / duration`` in [0, 1] as

    y(x) = h(x) + f(x),        f(x) = Psi(x)^T w              (thesis Eq. 3.1, 3.2)

where ``h`` is the elementary trajectory from start to goal and ``f`` the shape learned from
demonstrations on Gaussian radial basis kernels ``Psi``. The weights ``w`` have a Gaussian
distribution over the demonstrations (mean and full covariance), so new, human-like variations
can be sampled.

Adaptation: start, goal and via-points are imposed by making ``h`` piecewise linear through the
points ``(x_k, y_k - f(x_k))``, so that ``y(x_k) = y_k`` exactly for every constraint. This works
for points far outside the demonstrations (extrapolation), which a ProMP's conditioning cannot
do. Duration only rescales time: ``y`` is a function of the phase.

:class:`SynergyPrimitiveLibrary` holds one primitive per grasp type, trained on the kinematic
synergy trajectories of that type, and provides the specificity test of thesis 3.3.3.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from drake_prosthesis.errors import UserError


def _as_trajectory(t, y, n_dims: int | None, name: str) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2:
        raise UserError(f"{name}: positions must have shape (n_steps, n_dims); got {y.shape}")
    if t.shape != (len(y),):
        raise UserError(f"{name}: times must have shape ({len(y)},) to match positions; "
                        f"got {t.shape}")
    if len(t) < 2:
        raise UserError(f"{name}: a trajectory needs at least 2 samples")
    if n_dims is not None and y.shape[1] != n_dims:
        raise UserError(f"{name}: expected {n_dims} dimensions; got {y.shape[1]}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise UserError(f"{name}: contains NaN or infinite values")
    if np.any(np.diff(t) <= 0):
        raise UserError(f"{name}: times must be strictly increasing")
    return t, y


class ViaPointMovementPrimitive:
    """A Via-Point Movement Primitive over ``n_dims`` dimensions.

    Parameters
    ----------
    n_dims : dimensions of the trajectory (e.g. 6 kinematic synergies)
    n_basis : Gaussian kernels per dimension, centred evenly on the phase [0, 1]
    basis_width : kernel standard deviation in phase units (default: the centre spacing)
    regularization : ridge term of the weight regression

    Attributes (after :meth:`imitate`)
    ----------
    weight_mean_ : (n_basis, n_dims) mean shape weights
    weight_cov_ : (n_basis * n_dims, n_basis * n_dims) covariance of the flattened weights
    weights_ : (n_demos, n_basis, n_dims) the weights of each demonstration
    start_mean_, goal_mean_ : (n_dims,) mean start and goal of the demonstrations
    duration_ : mean demonstration duration in s
    """

    def __init__(self, n_dims: int, n_basis: int = 20, basis_width: float | None = None,
                 regularization: float = 1e-6):
        if n_dims < 1 or n_basis < 2:
            raise UserError(f"need n_dims >= 1 and n_basis >= 2; got {n_dims}, {n_basis}")
        self.n_dims = int(n_dims)
        self.n_basis = int(n_basis)
        self.basis_width = basis_width
        self.regularization = regularization

    # -- basis --------------------------------------------------------------------------------
    def basis(self, x) -> np.ndarray:
        """Kernel activations Psi(x), shape (len(x), n_basis), for phases x in [0, 1]."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        centres = np.linspace(0.0, 1.0, self.n_basis)
        width = self.basis_width or 1.0 / (self.n_basis - 1)
        return np.exp(-0.5 * ((x[:, None] - centres[None, :]) / width) ** 2)

    def shape(self, x, weights: np.ndarray | None = None) -> np.ndarray:
        """The learned shape f(x) = Psi(x)^T w, shape (len(x), n_dims)."""
        self._check_fitted()
        w = self.weight_mean_ if weights is None else np.asarray(weights, dtype=float)
        if w.shape != (self.n_basis, self.n_dims):
            raise UserError(f"weights must have shape ({self.n_basis}, {self.n_dims}); "
                            f"got {w.shape}")
        return self.basis(x) @ w

    # -- learning -----------------------------------------------------------------------------
    def imitate(self, T: Sequence, Y: Sequence) -> "ViaPointMovementPrimitive":
        """Learn from demonstrations.

        Parameters
        ----------
        T : n_demos arrays of times in s, each (n_steps_i,) (lengths may differ)
        Y : n_demos arrays of positions, each (n_steps_i, n_dims)
        """
        if len(T) != len(Y) or len(Y) == 0:
            raise UserError(f"imitate needs as many time arrays as trajectories (>= 1); got "
                            f"{len(T)} and {len(Y)}")
        weights, starts, goals, durations = [], [], [], []
        for i, (t, y) in enumerate(zip(T, Y)):
            t, y = _as_trajectory(t, y, self.n_dims, f"demonstration {i}")
            x = (t - t[0]) / (t[-1] - t[0])
            h = y[0] + x[:, None] * (y[-1] - y[0])
            P = self.basis(x)
            A = P.T @ P + self.regularization * np.eye(self.n_basis)
            weights.append(np.linalg.solve(A, P.T @ (y - h)))
            starts.append(y[0])
            goals.append(y[-1])
            durations.append(t[-1] - t[0])
        self.weights_ = np.stack(weights)
        self.weight_mean_ = self.weights_.mean(axis=0)
        flat = self.weights_.reshape(len(weights), -1)
        self.weight_cov_ = (np.cov(flat, rowvar=False) if len(weights) > 1
                            else np.zeros((flat.shape[1], flat.shape[1])))
        self.start_mean_ = np.mean(starts, axis=0)
        self.goal_mean_ = np.mean(goals, axis=0)
        self.duration_ = float(np.mean(durations))
        self.n_demonstrations_ = len(weights)
        return self

    def _check_fitted(self) -> None:
        if not hasattr(self, "weight_mean_"):
            raise UserError("the movement primitive has no demonstrations; call imitate() first")

    def sample_weights(self, n_samples: int = 1,
                       rng: np.random.Generator | int | None = None) -> np.ndarray:
        """Weights drawn from the demonstrations' Gaussian, shape (n_samples, n_basis, n_dims)."""
        self._check_fitted()
        rng = np.random.default_rng(rng)
        flat = rng.multivariate_normal(self.weight_mean_.ravel(), self.weight_cov_,
                                       size=n_samples, method="eigh")
        return flat.reshape(n_samples, self.n_basis, self.n_dims)

    # -- generation ---------------------------------------------------------------------------
    def generate(self, times=None, *, duration: float | None = None, n_steps: int = 101,
                 start=None, goal=None,
                 via_points: Sequence[tuple[float, Sequence[float]]] = (),
                 weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Generate a trajectory adapted to start, goal, via-points and duration.

        Parameters
        ----------
        times : (n_steps,) sample times in s from 0 (overrides ``duration`` / ``n_steps``: the
            duration is then ``times[-1] - times[0]``)
        duration : s (default: the mean demonstration duration)
        n_steps : samples when ``times`` is not given
        start, goal : (n_dims,) (default: the demonstrations' means)
        via_points : ``(t, y)`` pairs with t in s within [0, duration] and y (n_dims,); the
            trajectory passes through each exactly
        weights : (n_basis, n_dims) shape weights (default: the mean; see
            :meth:`sample_weights`)

        Returns
        -------
        times : (n_steps,) s;  positions : (n_steps, n_dims)
        """
        self._check_fitted()
        if times is not None:
            times = np.asarray(times, dtype=float)
            if times.ndim != 1 or len(times) < 2 or np.any(np.diff(times) <= 0):
                raise UserError("times must be a strictly increasing 1-D array of >= 2 samples")
            t0, duration = times[0], times[-1] - times[0]
        else:
            duration = self.duration_ if duration is None else float(duration)
            if not np.isfinite(duration) or duration <= 0:
                raise UserError(f"duration must be a positive time in s; got {duration}")
            if n_steps < 2:
                raise UserError(f"n_steps must be >= 2; got {n_steps}")
            t0, times = 0.0, np.linspace(0.0, duration, n_steps)
        start = self._point(self.start_mean_ if start is None else start, "start")
        goal = self._point(self.goal_mean_ if goal is None else goal, "goal")
        points = [(0.0, start), (1.0, goal)]
        for k, via in enumerate(via_points):
            try:
                t_v, y_v = via
            except (TypeError, ValueError):
                raise UserError(f"via-point {k} must be a (time, position) pair") from None
            x_v = float(t_v) / duration
            if not 0.0 <= x_v <= 1.0:
                raise UserError(f"via-point {k} at t = {t_v} s lies outside [0, {duration}] s")
            points.append((x_v, self._point(y_v, f"via-point {k}")))
        points.sort(key=lambda p: p[0])
        xs = np.array([p[0] for p in points])
        if np.any(np.diff(xs) <= 1e-12):
            raise UserError("two constraints (start, goal or via-points) share the same time")
        ys = np.stack([p[1] for p in points])
        shape_at = self.shape(xs, weights)
        x = (times - t0) / duration
        f = self.shape(x, weights)
        # Elementary trajectory: piecewise linear through y_k - f(x_k), so y(x_k) = y_k.
        h = np.column_stack([np.interp(x, xs, ys[:, d] - shape_at[:, d])
                             for d in range(self.n_dims)])
        return times, h + f

    def _point(self, y, name: str) -> np.ndarray:
        y = np.asarray(y, dtype=float).reshape(-1)
        if y.shape != (self.n_dims,) or not np.all(np.isfinite(y)):
            raise UserError(f"{name} must be {self.n_dims} finite values; got {np.shape(y)}")
        return y

    def reproduce(self, times, Y) -> np.ndarray:
        """The mean primitive with start and goal taken from a demonstration (thesis 3.3.3).

        times : (n_steps,) s;  Y : (n_steps, n_dims)  ->  (n_steps, n_dims)
        """
        times, Y = _as_trajectory(times, Y, self.n_dims, "trajectory")
        return self.generate(times - times[0], start=Y[0], goal=Y[-1])[1]


class SynergyPrimitiveLibrary:
    """One :class:`ViaPointMovementPrimitive` per grasp type (thesis 3.3.1).

    Parameters
    ----------
    n_basis, basis_width, regularization : passed to every primitive
    """

    def __init__(self, n_basis: int = 20, basis_width: float | None = None,
                 regularization: float = 1e-6):
        self.n_basis = n_basis
        self.basis_width = basis_width
        self.regularization = regularization

    def fit(self, T: Sequence, Y: Sequence, grasp_type: Sequence[str]) -> "SynergyPrimitiveLibrary":
        """Train one primitive per grasp type from synergy trajectories.

        T : n arrays of times (n_steps_i,) s;  Y : n arrays (n_steps_i, n_synergies);
        grasp_type : n labels
        """
        labels = np.asarray(grasp_type).astype(str)
        if not (len(T) == len(Y) == len(labels)) or len(Y) == 0:
            raise UserError(f"need matching, non-empty times, trajectories and grasp types; got "
                            f"{len(T)}, {len(Y)}, {len(labels)}")
        n_dims = np.asarray(Y[0]).reshape(len(Y[0]), -1).shape[1]
        self.primitives_: dict[str, ViaPointMovementPrimitive] = {}
        for c in sorted(set(labels)):
            idx = np.flatnonzero(labels == c)
            self.primitives_[c] = ViaPointMovementPrimitive(
                n_dims, self.n_basis, self.basis_width, self.regularization).imitate(
                [T[i] for i in idx], [Y[i] for i in idx])
        self.classes_ = np.array(list(self.primitives_), dtype=object)
        return self

    def __getitem__(self, grasp_type: str) -> ViaPointMovementPrimitive:
        if not hasattr(self, "primitives_"):
            raise UserError("the primitive library is not fitted; call fit() first")
        try:
            return self.primitives_[str(grasp_type)]
        except KeyError:
            raise UserError(f"no synergy primitive for grasp type {grasp_type!r}; the library "
                            f"has {', '.join(self.primitives_)}") from None

    def errors(self, times, Y) -> dict[str, float]:
        """RMS error of every type's mean primitive (start/goal from Y) reproducing Y."""
        return {c: float(np.sqrt(np.mean((p.reproduce(times, Y) - np.asarray(Y).reshape(
            len(times), -1)) ** 2))) for c, p in self.primitives_.items()}

    def classify(self, times, Y) -> str:
        """The grasp type whose primitive reproduces the trajectory best."""
        err = self.errors(times, Y)
        return min(err, key=err.get)

    def specificity(self, T: Sequence, Y: Sequence, grasp_type: Sequence[str]) -> dict:
        """Specificity test of thesis 3.3.3.

        For each demonstration every primitive generates a trajectory with the demonstration's
        start and goal; its RMS error is recorded.

        Returns
        -------
        dict with ``classes``; ``mean_error`` (n_types, n_types): row g = demonstrations of type
        g, column h = primitive h; ``own_best_per_type`` {g: whether primitive g has the lowest
        mean error over type g's demonstrations} (the thesis' criterion);
        ``all_types_specific`` (all of the former); ``demo_accuracy`` (fraction of single
        demonstrations whose own primitive is best) and ``confusion`` (n_types, n_types) counts.
        """
        labels = np.asarray(grasp_type).astype(str)
        classes = [str(c) for c in self.classes_]
        index = {c: i for i, c in enumerate(classes)}
        E = np.zeros((len(labels), len(classes)))
        for n, (t, y) in enumerate(zip(T, Y)):
            err = self.errors(t, y)
            E[n] = [err[c] for c in classes]
        mean_error = np.full((len(classes), len(classes)), np.nan)
        confusion = np.zeros((len(classes), len(classes)), dtype=int)
        for g in classes:
            rows = labels == g
            if rows.any():
                mean_error[index[g]] = E[rows].mean(axis=0)
        known = np.array([lab in index for lab in labels])
        for lab, row in zip(labels[known], E[known]):
            confusion[index[lab], int(np.argmin(row))] += 1
        own_best = {g: bool(np.nanargmin(mean_error[index[g]]) == index[g])
                    for g in classes if np.any(labels == g)}
        return {
            "classes": classes,
            "mean_error": mean_error,
            "own_best_per_type": own_best,
            "all_types_specific": bool(all(own_best.values())),
            "demo_accuracy": float(np.trace(confusion) / max(1, confusion.sum())),
            "confusion": confusion,
        }


def primitives_summary(library: SynergyPrimitiveLibrary) -> Mapping[str, dict]:
    """Per-type number of demonstrations and mean duration (for metrics files)."""
    return {c: {"n_demonstrations": p.n_demonstrations_, "duration_s": p.duration_}
            for c, p in library.primitives_.items()}
