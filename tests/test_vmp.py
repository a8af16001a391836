"""Via-Point Movement Primitives and the synergy primitive library (thesis 3.3)."""

import numpy as np
import pytest

from drake_prosthesis.errors import UserError
from drake_prosthesis.synergies.vmp import SynergyPrimitiveLibrary, ViaPointMovementPrimitive


def demos(kind="bump", n=8, seed=0, n_dims=2):
    """Toy demonstrations: a straight line from 0 to 1 plus a type-specific shape."""
    rng = np.random.default_rng(seed)
    T, Y = [], []
    for _ in range(n):
        dur = rng.uniform(0.8, 1.2)
        t = np.linspace(0, dur, int(rng.integers(60, 120)))
        x = t / dur
        shape = {"bump": np.sin(np.pi * x), "wave": np.sin(2 * np.pi * x),
                 "late": np.sin(np.pi * x ** 3)}[kind]
        amp = 0.5 + 0.05 * rng.normal(size=n_dims)
        start, goal = 0.05 * rng.normal(size=n_dims), 1 + 0.05 * rng.normal(size=n_dims)
        Y.append(start + x[:, None] * (goal - start) + amp * shape[:, None])
        T.append(t)
    return T, Y


def test_imitation_reproduces_the_demonstrated_shape():
    T, Y = demos("bump")
    vmp = ViaPointMovementPrimitive(n_dims=2, n_basis=15).imitate(T, Y)
    rec = vmp.reproduce(T[0], Y[0])
    assert np.max(np.abs(rec - Y[0])) < 0.05
    assert vmp.weights_.shape == (8, 15, 2)
    assert vmp.weight_cov_.shape == (30, 30)


def test_reaches_start_goal_and_via_points_exactly_even_outside_demos():
    vmp = ViaPointMovementPrimitive(n_dims=2, n_basis=15).imitate(*demos("bump"))
    start, goal = np.array([-3.0, 2.0]), np.array([5.0, -4.0])  # far outside the demos
    via = [(0.3, [10.0, 10.0]), (0.7, [-2.0, 0.5])]
    t, y = vmp.generate(duration=1.0, n_steps=101, start=start, goal=goal, via_points=via)
    assert np.allclose(y[0], start, atol=1e-12) and np.allclose(y[-1], goal, atol=1e-12)
    assert np.allclose(y[30], via[0][1], atol=1e-9)
    assert np.allclose(y[70], via[1][1], atol=1e-9)


def test_duration_scales_time_only():
    vmp = ViaPointMovementPrimitive(n_dims=2).imitate(*demos("bump"))
    t1, y1 = vmp.generate(duration=1.0, n_steps=51, start=[0, 0], goal=[1, 1])
    t2, y2 = vmp.generate(duration=2.5, n_steps=51, start=[0, 0], goal=[1, 1])
    assert t2[-1] == pytest.approx(2.5)
    assert np.allclose(t2, 2.5 * t1) and np.allclose(y1, y2)
    # via-points are in seconds: at 2.5 s duration, t = 1.25 s is mid-way
    _, y3 = vmp.generate(duration=2.5, n_steps=51, via_points=[(1.25, [3.0, 3.0])])
    assert np.allclose(y3[25], [3.0, 3.0])


def test_sampled_weights_vary_like_the_demonstrations():
    vmp = ViaPointMovementPrimitive(n_dims=2, n_basis=10).imitate(*demos("bump", n=20))
    W = vmp.sample_weights(200, rng=0)
    assert W.shape == (200, 10, 2)
    mid = np.array([vmp.generate(n_steps=3, start=[0, 0], goal=[1, 1], weights=w)[1][1]
                    for w in W])
    # demonstrated amplitude 0.5 +- 0.05 at mid phase on top of the straight line (0.5)
    assert mid.mean() == pytest.approx(1.0, abs=0.03)
    assert 0.02 < mid.std() < 0.1


def test_specificity_on_toy_primitives():
    T, Y, labels = [], [], []
    for k, kind in enumerate(["bump", "wave", "late"]):
        t, y = demos(kind, n=6, seed=k)
        T += t
        Y += y
        labels += [kind] * 6
    lib = SynergyPrimitiveLibrary(n_basis=15).fit(T, Y, labels)
    Tt, Yt, lt = [], [], []
    for k, kind in enumerate(["bump", "wave", "late"]):  # held-out demonstrations
        t, y = demos(kind, n=4, seed=10 + k)
        Tt += t
        Yt += y
        lt += [kind] * 4
    spec = lib.specificity(Tt, Yt, lt)
    assert spec["all_types_specific"]
    assert spec["demo_accuracy"] == 1.0
    assert lib.classify(Tt[5], Yt[5]) == "wave"


def test_clear_errors():
    vmp = ViaPointMovementPrimitive(n_dims=2)
    with pytest.raises(UserError, match="call imitate"):
        vmp.generate()
    with pytest.raises(UserError, match="expected 2 dimensions"):
        vmp.imitate([np.linspace(0, 1, 10)], [np.zeros((10, 3))])
    with pytest.raises(UserError, match="strictly increasing"):
        vmp.imitate([np.zeros(10)], [np.zeros((10, 2))])
    vmp.imitate(*demos())
    with pytest.raises(UserError, match="outside"):
        vmp.generate(duration=1.0, via_points=[(1.5, [0, 0])])
    with pytest.raises(UserError, match="goal must be 2"):
        vmp.generate(goal=[1, 2, 3])
    with pytest.raises(UserError, match="no synergy primitive for grasp type 'x'"):
        SynergyPrimitiveLibrary().fit(*demos(n=2), ["a", "a"])["x"]
