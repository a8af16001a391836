"""Ferrari-Canny epsilon: known answers, invariances, agreement with the full hull, the system."""

import numpy as np
import pytest

from drake_prosthesis.metrics.epsilon import (
    ferrari_canny_l1,
    ferrari_canny_l1_qhull,
    primitive_wrenches,
    robust_epsilon,
    wrench_hull_epsilon,
)

CUBE_HALF = 0.03


def cube_face_grasp():
    """Six contacts at the face centres of a cube, normals pointing in."""
    p = CUBE_HALF * np.vstack([np.eye(3), -np.eye(3)])
    return p, -p / CUBE_HALF


def sphere_grasp(n, radius=0.04, seed=0):
    """n contacts spread over a sphere (Fibonacci lattice, randomly rotated), normals to the centre."""
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    d = np.c_[np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)]
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    d = d @ q.T
    return radius * d, -d


def random_rotation(rng):
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def ellipsoid_grasp(n, rng, axes=(0.04, 0.05, 0.07)):
    a = np.asarray(axes)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    p = d * a
    nrm = -p / a**2
    return p, nrm / np.linalg.norm(nrm, axis=1, keepdims=True)


def test_two_point_contacts_have_no_force_closure():
    p, n = cube_face_grasp()
    assert ferrari_canny_l1(p[[0, 3]], n[[0, 3]], mu=1.0) == 0.0
    # Even with high friction and off-axis contacts: two points cannot resist torque about their line.
    p2 = np.array([[0.03, 0.01, 0.0], [-0.03, -0.01, 0.0]])
    n2 = -p2 / np.linalg.norm(p2, axis=1, keepdims=True)
    assert ferrari_canny_l1(p2, n2, mu=2.0) == 0.0


def test_cube_face_grasp_is_positive_and_matches_hull():
    p, n = cube_face_grasp()
    eps = ferrari_canny_l1(p, n, mu=0.5)
    assert eps > 0.1
    assert eps == pytest.approx(ferrari_canny_l1_qhull(p, n, mu=0.5), rel=1e-9)


def test_sphere_grasp_positive_and_grows_with_friction():
    p, n = sphere_grasp(12)
    e_low = ferrari_canny_l1(p, n, mu=0.3)
    e_high = ferrari_canny_l1(p, n, mu=0.8)
    assert 0.0 < e_low < e_high


def test_frictionless_grasps_are_zero():
    p, n = cube_face_grasp()
    assert ferrari_canny_l1(p, n, mu=0.0) == 0.0
    p, n = sphere_grasp(20)  # normals through the centre: no torque without friction
    assert ferrari_canny_l1(p, n, mu=0.0) == 0.0


def test_invariant_to_rotating_the_whole_grasp():
    rng = np.random.default_rng(3)
    for p, n in [cube_face_grasp(), sphere_grasp(10), ellipsoid_grasp(15, rng)]:
        eps = ferrari_canny_l1(p, n, mu=0.5)
        for _ in range(3):
            r = random_rotation(rng)
            assert ferrari_canny_l1(p @ r.T, n @ r.T, mu=0.5) == pytest.approx(eps, rel=1e-9)


def test_translating_contacts_with_the_com_leaves_epsilon_unchanged():
    # Points are given relative to the COM; moving the object and its contacts together by t in the
    # world gives the same relative points. Moving only the contacts (COM fixed) changes epsilon.
    rng = np.random.default_rng(4)
    p, n = ellipsoid_grasp(12, rng)
    com = np.zeros(3)
    eps = ferrari_canny_l1(p - com, n, mu=0.6)
    t = np.array([0.3, -1.2, 0.7])
    assert ferrari_canny_l1((p + t) - (com + t), n, mu=0.6) == pytest.approx(eps, rel=1e-12)
    assert ferrari_canny_l1(p + np.array([0.02, 0.0, 0.0]), n, mu=0.6) != pytest.approx(eps, rel=1e-3)


def test_agrees_with_full_hull_on_random_grasps():
    rng = np.random.default_rng(5)
    for count in (3, 4, 6, 10, 20):
        for mu in (0.2, 0.5, 1.0):
            p, n = ellipsoid_grasp(count, rng)
            ours = ferrari_canny_l1(p, n, mu=mu, num_edges=6)
            ref = ferrari_canny_l1_qhull(p, n, mu=mu, num_edges=6)
            assert ours == pytest.approx(ref, rel=1e-9, abs=1e-12)
    p, n = ellipsoid_grasp(20, rng)  # the benchmark size, 160 wrenches
    assert ferrari_canny_l1(p, n, 0.5) == pytest.approx(ferrari_canny_l1_qhull(p, n, 0.5), rel=1e-9)


def hand_like_grasp(n, rng, radius=0.033):
    """Contacts clustered around a thumb, four fingers and the palm on a cylinder (as the benchmark)."""
    centres = np.deg2rad([180.0, -40.0, -10.0, 20.0, 50.0, 0.0])
    heights = np.array([0.0, 0.03, 0.01, -0.01, -0.03, 0.0])
    digit = rng.integers(0, len(centres), size=n)
    az = centres[digit] + rng.normal(scale=0.15, size=n)
    z = heights[digit] + rng.normal(scale=0.01, size=n)
    return np.c_[radius * np.cos(az), radius * np.sin(az), z], -np.c_[np.cos(az), np.sin(az), np.zeros(n)]


def test_expanding_polytope_certifies_without_falling_back_to_qhull():
    # _epa_epsilon raises instead of falling back, so this checks the compiled loop itself.
    from drake_prosthesis.metrics.epsilon import _epa_epsilon, _qhull_epsilon

    rng = np.random.default_rng(11)
    closed = 0
    for make, count, mu, edges in [
        (ellipsoid_grasp, 20, 0.5, 8), (ellipsoid_grasp, 8, 0.3, 4), (ellipsoid_grasp, 30, 1.0, 8),
        (hand_like_grasp, 20, 0.5, 8), (hand_like_grasp, 12, 0.8, 6),
    ]:
        for _ in range(3):
            w = primitive_wrenches(*make(count, rng), mu, num_edges=edges)
            ref = _qhull_epsilon(w)
            closed += ref > 0
            assert _epa_epsilon(w) == pytest.approx(ref, rel=1e-9)
    assert closed >= 12  # mostly force-closure grasps (a positive epsilon to agree on)


def test_expanding_polytope_known_answers():
    # Cross-polytope conv(+-e_i): facets at 1/sqrt(6); cube conv({-1, 1}^6): facets at 1. Epsilon
    # is unchanged by an orthogonal map of wrench space.
    rng = np.random.default_rng(12)
    cube = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6)).reshape(6, -1).T
    q, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    for w, eps in [(np.vstack([np.eye(6), -np.eye(6)]), 6**-0.5), (cube, 1.0)]:
        assert wrench_hull_epsilon(w) == pytest.approx(eps, rel=1e-12)
        assert wrench_hull_epsilon(w @ q.T) == pytest.approx(eps, rel=1e-12)
        # Shifted by half a unit along one axis, the nearest facet comes closer by half.
        assert wrench_hull_epsilon(w + 0.5 * np.eye(6)[2]) == pytest.approx(0.5 * eps, rel=1e-12)


def test_expanding_polytope_origin_outside_and_small_capacity():
    from drake_prosthesis.metrics.epsilon import _epa_epsilon, _qhull_epsilon

    rng = np.random.default_rng(13)
    w = primitive_wrenches(*ellipsoid_grasp(20, rng), 0.5)
    eps = _epa_epsilon(w)
    assert _epa_epsilon(w, cap=8) == eps  # facet storage grows from 8 slots, same result
    shifted = w + 2.0 * np.abs(w).max() * np.eye(6)[0]  # origin well outside the hull
    assert _epa_epsilon(shifted) == 0.0 == _qhull_epsilon(shifted)


def test_import_compiles_nothing():
    import subprocess
    import sys

    code = "import sys, drake_prosthesis.metrics.epsilon; assert 'numba' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.slow
def test_compiles_in_memory_when_no_cache_directory_is_writable(monkeypatch):
    # A read-only install with no writable user cache: numba refuses cache=True with a
    # RuntimeError; the kernel is then compiled in memory, with no warning reaching the user.
    import warnings

    import numba

    import drake_prosthesis.metrics.epsilon as gq

    real_njit = numba.njit

    def njit_without_cache(*args, cache=False, **kwargs):
        if cache:
            raise RuntimeError("cannot cache function '_epa_loop': no locator available")
        return real_njit(*args, **kwargs)

    monkeypatch.setattr(numba, "njit", njit_without_cache)
    monkeypatch.setattr(gq, "_KERNEL", None)
    p, n = ellipsoid_grasp(20, np.random.default_rng(14))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        eps = gq.wrench_hull_epsilon(primitive_wrenches(p, n, 0.5))
    assert type(gq._KERNEL._cache).__name__ == "NullCache"
    monkeypatch.setattr(gq, "_KERNEL", None)  # do not leave the uncached kernel behind
    assert eps == pytest.approx(ferrari_canny_l1_qhull(p, n, 0.5), rel=1e-9)


def test_one_sided_grasp_is_zero_not_nan():
    # All contacts on a polar cap, every cone pointing downwards: no wrench can push the object up,
    # so the origin is outside the hull.
    p, n = sphere_grasp(60)
    top = p[:, 2] > 0.7 * 0.04
    assert top.sum() >= 7
    eps = ferrari_canny_l1(p[top], n[top], mu=0.5)
    assert eps == 0.0 and not np.isnan(eps)
    assert ferrari_canny_l1_qhull(p[top], n[top], mu=0.5) == 0.0


def test_torque_scale_is_used():
    p, n = sphere_grasp(8)
    default = ferrari_canny_l1(p, n, 0.5)
    assert ferrari_canny_l1(p, n, 0.5, torque_scale=1 / 0.04) == pytest.approx(default, rel=1e-9)
    assert ferrari_canny_l1(p, n, 0.5, torque_scale=1.0) != pytest.approx(default, rel=1e-3)


def test_primitive_wrenches_have_unit_normal_force():
    p, n = sphere_grasp(5)
    w = primitive_wrenches(p, n, mu=0.4, num_edges=8)
    assert w.shape == (40, 6)
    normal_part = np.einsum("ekj,ej->ek", w[:, :3].reshape(5, 8, 3), n)
    np.testing.assert_allclose(normal_part, 1.0)
    tangential = np.linalg.norm(w[:, :3].reshape(5, 8, 3) - n[:, None, :], axis=2)
    np.testing.assert_allclose(tangential, 0.4)


@pytest.mark.parametrize(
    "points, normals, mu, match",
    [
        (np.zeros((4, 2)), np.zeros((4, 2)), 0.5, "points must have shape"),
        (np.zeros((4, 3)), np.tile([0, 0, 1.0], (3, 1)), 0.5, "normals must have the same shape"),
        (np.full((2, 3), np.nan), np.tile([0, 0, 1.0], (2, 1)), 0.5, "NaN"),
        (np.zeros((2, 3)), np.tile([0, 0, 2.0], (2, 1)), 0.5, "unit"),
        (np.zeros((2, 3)), np.tile([0, 0, 1.0], (2, 1)), -0.1, "mu"),
    ],
)
def test_bad_input_raises(points, normals, mu, match):
    with pytest.raises(ValueError, match=match):
        ferrari_canny_l1(points, normals, mu)


def test_bad_wrenches_raise():
    with pytest.raises(ValueError, match="shape"):
        wrench_hull_epsilon(np.zeros((10, 5)))


def test_robust_epsilon_is_seeded_and_below_nominal_for_a_precision_grasp():
    # A three-finger precision grasp on a sphere is sensitive to pose errors (thesis 3.1.4).
    radius = 0.03
    ang = np.deg2rad([90.0, 210.0, 330.0])
    d = np.c_[np.cos(ang), np.sin(ang), np.zeros(3)]

    def on_sphere(points, normals):  # re-project moved contacts onto the sphere
        u = points / np.linalg.norm(points, axis=1, keepdims=True)
        return radius * u, -u

    a = robust_epsilon(radius * d, -d, 0.8, project=on_sphere, rng=7)
    b = robust_epsilon(radius * d, -d, 0.8, project=on_sphere, rng=7)
    np.testing.assert_array_equal(a.samples, b.samples)
    assert a.samples.shape == (50,)
    assert a.nominal > 0
    assert 0 <= a.mean < a.nominal
    # Zero perturbation reproduces the nominal value exactly.
    z = robust_epsilon(radius * d, -d, 0.8, n_samples=3, max_translation=0.0, max_rotation=0.0, rng=0)
    np.testing.assert_allclose(z.samples, z.nominal)


def test_robust_epsilon_bad_arguments():
    p, n = cube_face_grasp()
    with pytest.raises(ValueError, match="n_samples"):
        robust_epsilon(p, n, 0.5, n_samples=0)
    with pytest.raises(ValueError, match="max_rotation"):
        robust_epsilon(p, n, 0.5, max_rotation=4.0)


# ---------------------------------------------------------------------------------------------
# GraspQuality system on a tiny plant: a sphere "object" caged by four fixed "finger" spheres at
# the corners of a tetrahedron, plus fixed "table" spheres that also touch it but are not hand.

OBJ_R, FINGER_R, PENETRATION = 0.04, 0.015, 0.001


def _tetra():
    d = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _build_plant(hydroelastic: bool):
    """Plant with finger spheres on welded hand bodies and a table sphere on the world."""
    from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                                  AddRigidHydroelasticProperties, ProximityProperties, Sphere)
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, ContactModel, CoulombFriction
    from pydrake.multibody.tree import SpatialInertia, UnitInertia
    from pydrake.systems.framework import DiagramBuilder

    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=1e-3)
    plant.set_contact_model(ContactModel.kHydroelastic if hydroelastic else ContactModel.kPoint)

    def props(compliant):
        p = ProximityProperties()
        AddContactMaterial(friction=CoulombFriction(0.8, 0.8), properties=p)
        if hydroelastic and compliant:
            AddCompliantHydroelasticProperties(resolution_hint=0.01, hydroelastic_modulus=1e6, properties=p)
        elif hydroelastic:
            AddRigidHydroelasticProperties(resolution_hint=0.003, properties=p)
        return p

    obj = plant.AddRigidBody("object", SpatialInertia(0.2, np.zeros(3), UnitInertia.SolidSphere(OBJ_R)))
    plant.RegisterCollisionGeometry(obj, RigidTransform(), Sphere(OBJ_R), "object", props(True))
    # Two opposite "table" spheres keep the object in equilibrium, so contact forces stay normal.
    centres = np.vstack([_tetra(), [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]]) * (OBJ_R + FINGER_R - PENETRATION)
    fingers = []
    for i in range(4):
        b = plant.AddRigidBody(f"phalanx{i}", SpatialInertia(0.01, np.zeros(3), UnitInertia.SolidSphere(0.01)))
        plant.WeldFrames(plant.world_frame(), b.body_frame(), RigidTransform(centres[i]))
        plant.RegisterCollisionGeometry(b, RigidTransform(), Sphere(FINGER_R), f"finger{i}", props(False))
        fingers.append(b)
    for i, c in enumerate(centres[4:]):  # not hand: must be ignored
        plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(c), Sphere(FINGER_R),
                                        f"table{i}", props(False))
    plant.mutable_gravity_field().set_gravity_vector(np.zeros(3))
    plant.Finalize()
    return builder, plant, obj, fingers


def _run_system(hydroelastic: bool, rate_hz=10.0):
    from pydrake.systems.analysis import Simulator

    from drake_prosthesis.systems.grasp_quality import GraspQuality, GraspQualityParams

    builder, plant, obj, fingers = _build_plant(hydroelastic)
    gq = builder.AddSystem(GraspQuality(plant, obj, fingers, GraspQualityParams(rate_hz=rate_hz, friction_coefficient=0.8)))
    builder.Connect(plant.get_contact_results_output_port(), gq.get_input_port(0))
    builder.Connect(plant.get_body_poses_output_port(), gq.get_input_port(1))
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.002)
    ctx = gq.GetMyContextFromRoot(sim.get_context())
    return gq, ctx, sim


def _expected_epsilon():
    d = _tetra()
    return ferrari_canny_l1(OBJ_R * d, -d, 0.8)


@pytest.mark.parametrize("hydroelastic", [False, True])
def test_grasp_quality_system_counts_hand_contacts_and_computes_epsilon(hydroelastic):
    gq, ctx, _ = _run_system(hydroelastic)
    assert gq.GetOutputPort("num_contacts").Eval(ctx)[0] == 4  # the table contact is ignored
    eps = gq.GetOutputPort("epsilon").Eval(ctx)[0]
    assert eps > 0
    assert eps == pytest.approx(_expected_epsilon(), rel=0.05)
    p, n = gq.contacts_in_object_frame(ctx)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    # Normals point into the object: opposite to the contact's direction from the centre.
    assert np.all(np.einsum("ij,ij->i", p, n) < 0)


def test_grasp_quality_system_updates_only_at_its_rate():
    gq, ctx, sim = _run_system(False, rate_hz=10.0)
    state = ctx.get_discrete_state(0)
    state.SetAtIndex(0, -1.0)  # marker: no update should overwrite it before t = 0.1 s
    sim.AdvanceTo(0.05)
    assert gq.GetOutputPort("epsilon").Eval(ctx)[0] == -1.0
    sim.AdvanceTo(0.101)
    assert gq.GetOutputPort("epsilon").Eval(ctx)[0] > 0


def test_grasp_quality_system_rejects_bad_configuration():
    from drake_prosthesis.systems.grasp_quality import GraspQuality, GraspQualityParams

    _, plant, obj, fingers = _build_plant(False)
    with pytest.raises(ValueError, match="rate_hz"):
        GraspQuality(plant, obj, fingers, GraspQualityParams(rate_hz=0.0))
    with pytest.raises(ValueError, match="also listed"):
        GraspQuality(plant, obj, fingers + [obj])


def test_too_many_primitive_wrenches_are_refused_quickly():
    """20 contacts x 1700 cone edges = 34000 wrenches: beyond the exact method, where the Qhull
    fallback ran for minutes -- a clear ValueError instead."""
    import time

    from drake_prosthesis.metrics.epsilon import ferrari_canny_l1

    rng = np.random.default_rng(0)
    p = rng.normal(size=(20, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="32768"):
        ferrari_canny_l1(0.05 * p, -p, 0.5, num_edges=1700)
    assert time.perf_counter() - t0 < 5.0


def test_contacts_far_from_the_centre_of_mass_are_refused_not_answered_wrongly():
    rng = np.random.default_rng(0)
    n = rng.normal(size=(6, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p = -0.05 * n  # a 5 cm grasp around the centre of mass
    near = ferrari_canny_l1(p + [1e3, 300.0, 0.0], n, 0.5)  # ratio 2e4: resolvable
    assert near > 0 and near == pytest.approx(ferrari_canny_l1_qhull(p + [1e3, 300.0, 0.0], n, 0.5), rel=1e-6)
    with pytest.raises(ValueError, match="relative to the object's centre of mass"):
        ferrari_canny_l1(p + [1e6, 3e5, 0.0], n, 0.5)  # world coordinates by mistake
    with pytest.raises(ValueError, match="torque_scale x largest contact distance"):
        ferrari_canny_l1(p + [5e3, 0.0, 0.0], n, 0.5, torque_scale=100.0)  # 0 before, not the value
    with pytest.raises(ValueError, match="relative to the object's centre of mass"):
        robust_epsilon(p + [1e6, 0.0, 0.0], n, 0.5, rng=0)
