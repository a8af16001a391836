"""Human-like timing of reach-and-grasp motions (shared by the kinematic and database studies).

Finger joints go from the relaxed flat hand through an opening preshape whose aperture peaks
at about 60-70 % of the movement (Jeannerod 1984) to the final grasp; the thumb closes first
and the long fingers follow index to little. Each closure follows a minimum-jerk profile
(Flash & Hogan 1985), so joint velocities are bell-shaped.
"""

from __future__ import annotations

import numpy as np

from drake_prosthesis.plant.human_hand import JIDX, LOWER_22, UPPER_22


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    """Minimum-jerk position profile on ``u`` clipped to [0, 1] (0 -> 0, 1 -> 1)."""
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (10.0 - 15.0 * u + 6.0 * u ** 2)


# Closing onset (fraction of movement time) per finger: thumb first, then index ... little.
_ONSET = {"T": 0.30, "I": 0.38, "M": 0.41, "R": 0.44, "L": 0.47}


def finger_trajectory(q_final: np.ndarray, q_preshape: np.ndarray, n: int,
                      rng: np.random.Generator, aperture_peak: float = 0.62,
                      opening_rad: float = 0.25) -> np.ndarray:
    """Joint trajectory ``(n, 22)`` rad from the flat hand (row 0) to ``q_final`` (last row).

    Parameters
    ----------
    q_final : ndarray, shape (22,)
        Final grasp posture.
    q_preshape : ndarray, shape (22,)
        Preshape (spread, thumb abduction) taken while the hand opens.
    n : int
        Number of samples.
    rng : numpy Generator
        Trial-level timing variation.
    aperture_peak : float
        Time of maximal hand opening, fraction of the movement.
    opening_rad : float
        Extra extension of the long fingers (MCP) and thumb at the aperture peak.
    """
    tau = np.linspace(0.0, 1.0, n)[:, None]
    q_open = q_preshape.copy()
    for f in "IMRL":
        q_open[JIDX[f + "MCP"]] -= opening_rad
        q_open[JIDX[f + "PIP"]] = 0.1
        q_open[JIDX[f + "DIP"]] = 0.05
    q_open[JIDX["TMCP"]] -= 0.5 * opening_rad
    q_open[JIDX["TCMC"]] -= 0.5 * opening_rad
    q_open = np.clip(q_open, LOWER_22, UPPER_22)
    opening = minimum_jerk(tau / aperture_peak)
    q = np.empty((n, 22))
    jitter = rng.normal(0.0, 0.025)
    for name, j in JIDX.items():
        onset = _ONSET[name[0]] + jitter + rng.normal(0.0, 0.01)
        onset = min(onset, aperture_peak - 0.05)
        close = minimum_jerk((tau[:, 0] - onset) / (1.0 - onset))
        q[:, j] = (1.0 - close) * opening[:, 0] * q_open[j] + close * q_final[j]
    q[0] = 0.0
    q[-1] = q_final
    return np.clip(q, LOWER_22, UPPER_22)


def quat_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """Quaternions ``(..., 4)`` [w, x, y, z] from roll-pitch-yaw ``(..., 3)`` rad (Z-Y-X)."""
    r, p, y = (np.asarray(rpy)[..., i] * 0.5 for i in range(3))
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    q = np.stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                  cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy], axis=-1)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)
