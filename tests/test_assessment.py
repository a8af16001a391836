"""The 4-point assessment on hand-made trajectories (thesis 5.2)."""

import numpy as np
import pytest

from drake_prosthesis.metrics.assessment import assess_grasp

PHASES = {"lift_start": 1.0, "hold_end": 5.0, "rotate_start": 5.0, "end": 9.0}
T = np.linspace(0.0, 9.0, 901)


def _poses(offset_fn=lambda t: np.zeros(3), angle_fn=lambda t: 0.0):
    X = np.tile(np.eye(4), (len(T), 1, 1))
    for k, t in enumerate(T):
        a = angle_fn(t)
        X[k, :3, :3] = [[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]]
        X[k, :3, 3] = np.array([0.05, 0.0, 0.05]) + offset_fn(t)
    return X


def _height(lift=0.1, drop_at=None):
    z = 0.05 + np.clip((T - 1.0) / 1.0, 0, 1) * lift
    if drop_at is not None:
        z[T >= drop_at] = 0.05
    return z


def test_firm_grasp_scores_4():
    r = assess_grasp(T, _poses(), _height(), PHASES, 0.1)
    assert r.score == 4 and r.no_motion_rotating


def test_slip_while_lifting_loses_one_point():
    slip = lambda t: np.array([0, 0, -0.008 * np.clip(t - 1.0, 0, 1)])
    r = assess_grasp(T, _poses(slip), _height(), PHASES, 0.1)
    assert (r.grasped_and_lifted, r.no_motion_lifting, r.stays_in_hand) == (True, False, True)
    assert r.score == 3 and r.slip_lifting_m == pytest.approx(0.008, rel=1e-3)


def test_turning_in_hand_while_rotating_loses_the_last_point():
    turn = lambda t: np.radians(12.0) * np.clip(t - 5.0, 0, 1)
    r = assess_grasp(T, _poses(angle_fn=turn), _height(), PHASES, 0.1)
    assert r.score == 3 and not r.no_motion_rotating
    assert r.slip_rotating_deg == pytest.approx(12.0, rel=1e-3)


def test_object_dropped_while_rotating_scores_2():
    fall = lambda t: np.array([0, 0, -0.2]) if t >= 6.0 else np.zeros(3)
    r = assess_grasp(T, _poses(fall), _height(drop_at=6.0), PHASES, 0.1)
    assert (r.grasped_and_lifted, r.no_motion_lifting, r.stays_in_hand, r.no_motion_rotating) == (True, True, False, False)
    assert r.score == 2


def test_object_left_on_the_table_scores_0():
    r = assess_grasp(T, _poses(lambda t: np.array([0, 0, -0.1 * np.clip(t - 1, 0, 1)])), _height(lift=0.0), PHASES, 0.1)
    assert r.score == 0


def test_nan_poses_score_0_and_bad_shapes_raise():
    X = _poses()
    X[500] = np.nan
    assert assess_grasp(T, X, _height(), PHASES, 0.1).score == 0
    with pytest.raises(ValueError, match="X_PO"):
        assess_grasp(T, X[:10], _height(), PHASES, 0.1)
    with pytest.raises(ValueError, match="hold_end"):
        assess_grasp(T, _poses(), _height(), {"lift_start": 1.0}, 0.1)
