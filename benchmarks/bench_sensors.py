"""Per-tick cost of the EMG, IMU, distance, camera, recognizer and virtual-user systems.

Two measurements, both printed:

1. Inside the default diagram (drake_prosthesis/diagrams/default.yaml's station, point contact, 1 ms step): the
   station driven by a VirtualUser (SAC script, open loop), without and with the full sensor
   suite. Each Python system's update callback is timed (calls, mean us per call, ms per
   simulated second), and the real-time factors give the total overhead including the C++
   parts (Accelerometer/Gyroscope, the IMU's 1 kHz anti-aliasing filter, VTK renders).
2. The EMG pair alone, 10 s of signal at 1 kHz, with frames of 1 and 10 samples: cost per
   1 ms EMG tick.

Usage: .venv/bin/python benchmarks/bench_sensors.py [--sim-time 6] [--repeats 1]
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from collections import defaultdict

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from drake_prosthesis.plant.objects import get_object
from drake_prosthesis.simulation.scenario import default_scenario_path, load_scenario
from drake_prosthesis.simulation.station import build_station
from drake_prosthesis.systems import camera, distance, emg, imu, recognizer, virtual_user
from drake_prosthesis.plant.forearm import mount_positions, palm_grasp_pose

STATS: dict = defaultdict(lambda: [0, 0.0])


def _timed(cls, name):
    original = getattr(cls, name)

    @functools.wraps(original)
    def wrapper(self, *a, **k):
        t0 = time.thread_time()  # CPU time of this thread: robust to other jobs on the machine
        try:
            return original(self, *a, **k)
        finally:
            s = STATS[cls.__name__]
            s[0] += 1
            s[1] += time.thread_time() - t0
    setattr(cls, name, wrapper)


for _cls, _name in [(emg.EmgSource, "_update"), (emg.EmgDecoder, "_update"), (imu.ImuSampler, "_update"),
                    (imu.OrientationEstimator, "_update"), (imu.GestureDetector, "_update"),
                    (distance.DistanceSensor, "_update"), (camera.PalmCamera, "_poll"),
                    (recognizer.ObjectRecognizer, "_update"), (virtual_user.VirtualUser, "_update")]:
    _timed(_cls, _name)


def add_sensor_suite(b, station_sys, station, user, imu_params=None):
    """EMG, IMU + gestures, ToF and palm camera + recognizer on the station's palm."""
    plant = station.plant
    hand = station.hand
    src, dec = emg.add_emg(b, user.emg_source_params(), emg.EmgDecoderParams(
        calibration=emg.run_calibration_protocol(emg.EmgSource(user.emg_source_params()))))
    b.Connect(user.GetOutputPort("muscle_activation"), src.GetInputPort("muscle_activation"))
    sensor = imu.add_imu(b, plant, plant.GetFrameByName("imu", hand), imu_params, source=station_sys)
    imu.add_imu_gestures(b, sensor.GetOutputPort("measurement"))
    query = station_sys.GetOutputPort("query_object")
    distance.add_distance_sensor(b, plant, station.scene_graph, plant.GetFrameByName("tof_sensor", hand),
                                 query_port=query)
    cam = camera.add_palm_camera(b, plant, station.scene_graph, plant.GetFrameByName("palm_camera", hand),
                                 query_port=query)
    first = b.AddSystem(MatrixGain(np.array([[1.0, 0.0, 0.0]])))  # flexor pulses request captures
    b.Connect(dec.GetOutputPort("command_counts"), first.get_input_port())
    b.Connect(first.get_output_port(), cam.GetInputPort("capture_request"))
    labels = camera.object_labels(plant, {station.object_body.name(): station.object_instance})
    labels = {k: "tomato_soup_can" for k in labels}
    rec = b.AddSystem(recognizer.ConfusionMatrixRecognizer(recognizer.DEFAULT_CLASSES, labels, confusion=0.9))
    for port in ("color_image", "label_image", "capture_count"):
        b.Connect(cam.GetOutputPort(port), rec.GetInputPort(port))


def build(sensors: bool, imu_params=None):
    s = load_scenario(default_scenario_path())
    station = build_station(s, controller="python")
    spec = get_object(s.object.name)
    center = np.array([s.object.x, s.object.y, spec.height / 2])
    X = palm_grasp_pose(s.forearm.approach, center, math.radians(s.object.yaw_deg), spec, station.dims,
                        s.forearm.clearance, s.forearm.grasp_height)
    grasp_q = mount_positions(X)
    start_q = grasp_q.copy()
    start_q[:3] -= 0.2 * X.rotation().col(2)
    start_q[2] += 0.05
    task = virtual_user.VirtualUserTask(scheme="sac", start_q=tuple(start_q), grasp_q=tuple(grasp_q),
                                        open_loop_wait_s=0.5, hold_s=1.0)
    b = DiagramBuilder()
    st = b.AddSystem(station.diagram)
    user = b.AddNamedSystem("user", virtual_user.VirtualUser(task, virtual_user.SubjectParams(seed=1)))
    b.Connect(user.GetOutputPort("forearm_desired_state"), st.GetInputPort("forearm_desired_state"))
    b.Connect(b.AddSystem(ConstantVectorSource(np.zeros(3))).get_output_port(), st.GetInputPort("hand_command"))
    if st.HasInputPort("motor_effort_limit"):  # optional input of the station
        n = st.GetInputPort("motor_effort_limit").size()
        eff = b.AddSystem(ConstantVectorSource(np.full(n, s.hand.effort_limit)))
        b.Connect(eff.get_output_port(), st.GetInputPort("motor_effort_limit"))
    if sensors:
        add_sensor_suite(b, st, station, user, imu_params)
    diagram = b.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    pc = station.plant.GetMyMutableContextFromRoot(ctx)
    station.plant.SetPositions(pc, station.mount, start_q)
    station.plant.SetFreeBodyPose(pc, station.object_body, RigidTransform(
        RollPitchYaw(0, 0, math.radians(s.object.yaw_deg)), [s.object.x, s.object.y, spec.height / 2 + 1e-4]))
    return sim


def run(sensors: bool, sim_time: float, imu_params=None) -> float:
    """Real-time factor by CPU time (wall time is printed in the notes when they differ)."""
    sim = build(sensors, imu_params)
    sim.Initialize()
    STATS.clear()
    t0, w0 = time.thread_time(), time.perf_counter()
    sim.AdvanceTo(sim_time)
    cpu, wall = time.thread_time() - t0, time.perf_counter() - w0
    if wall > 1.3 * cpu:
        print(f"  note: wall {wall:.1f} s vs CPU {cpu:.1f} s: the machine is busy; factors use CPU time")
    return sim_time / cpu


def emg_alone(frame: int, seconds: float = 10.0) -> float:
    b = DiagramBuilder()
    src, dec = emg.add_emg(b, emg.EmgSourceParams(frame_samples=frame), emg.EmgDecoderParams(frame_samples=frame))
    b.Connect(b.AddSystem(ConstantVectorSource([0.3, 0.0])).get_output_port(), src.GetInputPort("muscle_activation"))
    sim = Simulator(b.Build())
    sim.Initialize()
    t0 = time.thread_time()
    sim.AdvanceTo(seconds)
    return (time.thread_time() - t0) / (seconds * 1000.0) * 1e6  # CPU us per 1 ms EMG tick


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-time", type=float, default=6.0)
    ap.add_argument("--repeats", type=int, default=1)
    a = ap.parse_args()
    print(f"default diagram (station, point contact, 1 ms), VirtualUser SAC script, {a.sim_time:.0f} s simulated")
    base = max(run(False, a.sim_time) for _ in range(a.repeats))
    base_stats = dict(STATS)
    full = 0.0
    for _ in range(a.repeats):
        r = run(True, a.sim_time)
        if r > full:
            full, full_stats = r, dict(STATS)
    print(f"  real-time factor (CPU time) without sensors: {base:.2f}   with the sensor suite: {full:.2f}   "
          f"(sensor overhead {100 * (1 / full - 1 / base) * base:.0f} % of the base run time)")
    print(f"  {'Python system (CPU time)':<26}{'calls/s':>8}{'us/call':>10}{'ms per sim s':>14}")
    for name, (n, sec) in sorted(full_stats.items(), key=lambda kv: -kv[1][1]):
        print(f"  {name:<26}{n / a.sim_time:>8.0f}{1e6 * sec / max(n, 1):>10.1f}{1e3 * sec / a.sim_time:>14.2f}")
    no_aa = run(True, a.sim_time, imu.ImuParams(anti_alias_cutoff_hz=None))
    print(f"  with the suite but no 1 kHz IMU anti-aliasing filter (C++): {no_aa:.2f}")
    vu = base_stats.get("VirtualUser", [0, 0.0])
    print(f"  (VirtualUser without sensors: {1e6 * vu[1] / max(vu[0], 1):.1f} us/call)")
    print("EMG source + decoder alone, 10 s at 1 kHz:")
    for frame in (1, 10):
        print(f"  frame_samples={frame:>2}: {emg_alone(frame):6.1f} us per 1 ms EMG tick (both systems)")


if __name__ == "__main__":
    main()
