"""Palm time-of-flight sensor: rendered ray vs. true distance, range limits, dropouts."""

import numpy as np
import pytest
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from drake_prosthesis.systems.distance import (STATUS_DROPOUT, STATUS_OK, STATUS_OUT_OF_RANGE,
                                               DistanceSensorParams, add_distance_sensor)
from drake_prosthesis.testing import add_forearm_rig

PALM_THICKNESS = 0.028
BOX_TOP = 0.10  # a 0.2 m box centred at z = 0


def build(palm_z, params=None, x=0.0):
    b = DiagramBuilder()
    rig = add_forearm_rig(b, objects={"box": (Box(0.2, 0.2, 0.2), RigidTransform([0.0, 0.0, 0.0]))})
    pose = np.array([x, 0.0, palm_z, 0.0, 0.0, np.pi])  # palm facing down
    src = b.AddSystem(ConstantVectorSource(np.concatenate([pose, np.zeros(6)])))
    b.Connect(src.get_output_port(), rig.desired_state_input_port)
    sensor = add_distance_sensor(b, rig.plant, rig.scene_graph,
                                 rig.plant.GetFrameByName("tof_sensor", rig.prosthesis), params)
    sim = Simulator(b.Build())
    rig.set_mount_pose(rig.plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), pose)
    return sim, sensor


def readings(sim, sensor, t_end, every=0.02):
    ctx = sensor.GetMyContextFromRoot(sim.get_context())
    out = []
    for t in np.arange(every, t_end + 1e-9, every):
        sim.AdvanceTo(t)
        out.append((sensor.GetOutputPort("distance").Eval(ctx)[0], sensor.GetOutputPort("status").Eval(ctx)[0],
                    sensor.GetOutputPort("true_distance").Eval(ctx)[0]))
    return np.array(out)


def test_reading_matches_true_distance_within_noise():
    p = DistanceSensorParams(seed=3)
    palm_z = BOX_TOP + 0.15 + PALM_THICKNESS / 2 + 0.001  # sensor face 0.15 m above the box
    r = readings(*build(palm_z, p), 1.0)
    assert np.all(r[:, 1] == STATUS_OK)
    np.testing.assert_allclose(r[:, 2], 0.15, atol=1e-3)          # the render itself is exact
    sigma = p.noise_std_m + p.noise_std_relative * 0.15
    err = r[:, 0] - 0.15
    assert np.all(np.abs(err) < 4 * sigma)
    assert err.std() == pytest.approx(sigma, rel=0.4)


def test_out_of_range_and_missing_the_object():
    p = DistanceSensorParams(max_range_m=0.3)
    far = readings(*build(BOX_TOP + 0.5, p), 0.1)
    assert np.all(far[:, 1] == STATUS_OUT_OF_RANGE) and np.all(far[:, 0] == 0.3)
    beside = readings(*build(BOX_TOP + 0.1, DistanceSensorParams(), x=0.5), 0.1)  # looks at the floor-less void
    assert np.all(beside[:, 1] == STATUS_OUT_OF_RANGE) and np.all(np.isinf(beside[:, 2]))


def test_dropout_window_holds_last_value_and_flags_it():
    p = DistanceSensorParams(dropout_windows=[(0.3, 0.5)], seed=1)
    r = readings(*build(BOX_TOP + 0.1 + PALM_THICKNESS / 2 + 0.001, p), 0.8)
    t = np.arange(1, len(r) + 1) * 0.02
    inside = (t > 0.32) & (t < 0.48)
    assert np.all(r[inside, 1] == STATUS_DROPOUT)
    assert np.all(r[inside, 0] == r[inside, 0][0])               # held
    assert np.all(r[t > 0.54, 1] == STATUS_OK)


def test_cone_sees_the_closest_return():
    # Beside the box edge: the central ray misses, a 25 deg cone still catches the corner.
    p = DistanceSensorParams(cone_pixels=9, fov_deg=25.0)
    r = readings(*build(BOX_TOP + 0.1, p, x=0.115), 0.1)
    assert np.all(r[:, 1] == STATUS_OK) and np.all(r[:, 2] < 0.12)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="min_range_m"):
        DistanceSensorParams(min_range_m=2.0).validate()
    with pytest.raises(ValueError, match="dropout_windows"):
        DistanceSensorParams(dropout_windows=[(1.0, 0.5)]).validate()


@pytest.mark.parametrize("gap", [0.006, 0.003])
def test_nearer_than_the_minimum_range_reads_too_close(gap):
    """The sensor face 6 or 3 mm above the box (minimum range 10 mm): status too close, distance
    reads the 10 mm minimum -- not out of range, and not the box's far side seen through a
    clipped near face (which the 3 mm case read before: 0.203 m)."""
    from drake_prosthesis.systems.distance import STATUS_TOO_CLOSE

    p = DistanceSensorParams(seed=1)
    r = readings(*build(BOX_TOP + gap + PALM_THICKNESS / 2 + 0.001, p), 0.1)
    assert np.all(r[:, 1] == STATUS_TOO_CLOSE) and np.all(r[:, 0] == p.min_range_m)
    assert np.all(r[:, 2] == pytest.approx(gap, abs=1e-4))


def test_the_palm_sensor_does_not_see_its_own_hand():
    """On the prosthesis (default episode, hand aimed at the can from 12 cm): the reading is the
    can's distance, not the palm's own silicone pad 1 mm in front of the sensor."""
    from pydrake.systems.analysis import Simulator

    from drake_prosthesis.simulation.episode import build_episode_diagram
    from drake_prosthesis.simulation.scenario import default_scenario_path, load_scenario
    from drake_prosthesis.simulation.common import set_station_state

    sc = load_scenario(default_scenario_path())
    ed = build_episode_diagram(sc, 0)
    sim = Simulator(ed.diagram)
    set_station_state(ed.station, sc, sim.get_mutable_context(), ed.start_q)
    sim.AdvanceTo(2.0)
    tof = ed.diagram.GetSubsystemByName("distance_sensor")
    ctx = tof.GetMyContextFromRoot(sim.get_context())
    assert tof.GetOutputPort("status").Eval(ctx)[0] == STATUS_OK
    assert tof.GetOutputPort("distance").Eval(ctx)[0] > 0.05
