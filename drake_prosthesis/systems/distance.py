"""Palm time-of-flight distance sensor.

Semi-autonomous control closes the hand when the palm distance sensor reads the object closer
than a threshold (thesis 5.4.1); the study saw this fail on the curved lemon (thesis 5.4.2).
The sensor is a depth camera rendered by Drake's VTK engine: one pixel is a single ray along the
sensor frame's +z, ``cone_pixels > 1`` samples a square cone of ``fov_deg`` and reports the
closest return. The render runs only at the sensor's update rate (the depth image is pulled
inside a periodic update; the outputs are state), so the plant's 1 ms step does not render.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import Value
from pydrake.geometry import (ClippingRange, DepthRange, DepthRenderCamera, MakeRenderEngineVtk,
                              RenderCameraCore, RenderEngineVtkParams)
from pydrake.math import RigidTransform
from pydrake.multibody.tree import Frame
from pydrake.systems.framework import Context, DiagramBuilder, DiscreteValues, LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageDepth32F, RgbdSensor

from drake_prosthesis.systems.sensor_signal import CounterNoise

#: ``status`` output codes.
STATUS_OK, STATUS_OUT_OF_RANGE, STATUS_DROPOUT, STATUS_TOO_CLOSE = 0, 1, 2, 3
#: Codes whose distance a controller may use: a valid reading, or one below the minimum range
#: (the surface is nearer than ``min_range_m``: the distance output then is ``min_range_m``).
USABLE_STATUS = (STATUS_OK, STATUS_TOO_CLOSE)

DEFAULT_RENDERER = "vtk"


@dataclass
class DistanceSensorParams:
    """Parameters of :class:`DistanceSensor`.

    Attributes
    ----------
    rate_hz : float
        Measurement rate, Hz (small ToF modules run 10-50 Hz; 30 Hz is a 33 ms timing budget).
        Each measurement is one VTK render (about 1-4 ms of wall time here).
    min_range_m, max_range_m : float
        Readings outside [min, max] are out of range.
    noise_std_m : float
        Constant part of the Gaussian noise, m.
    noise_std_relative : float
        Part of the noise proportional to distance (std = noise_std_m + relative * d).
    cone_pixels : int
        Pixels per side of the rendered depth patch (1 = one ray).
    fov_deg : float
        Full field of view of the patch when cone_pixels > 1, deg.
    dropout_probability : float
        Chance that a single measurement is lost (random dropout), per sample.
    dropout_windows : list of (float, float)
        Intervals (t_start, t_end) in s during which every measurement is lost (fault injection).
    seed : int
    renderer_name : str
        SceneGraph renderer to use; :func:`add_distance_sensor` adds a VTK one if missing.
    """

    rate_hz: float = 30.0
    min_range_m: float = 0.01
    max_range_m: float = 1.2
    noise_std_m: float = 0.002
    noise_std_relative: float = 0.01
    cone_pixels: int = 1
    fov_deg: float = 25.0
    dropout_probability: float = 0.0
    dropout_windows: list[tuple[float, float]] = field(default_factory=list)
    seed: int = 0
    renderer_name: str = DEFAULT_RENDERER

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        if self.rate_hz <= 0:
            raise ValueError(f"rate_hz must be > 0, got {self.rate_hz}")
        if not 0 < self.min_range_m < self.max_range_m:
            raise ValueError(f"need 0 < min_range_m < max_range_m, got {self.min_range_m}, {self.max_range_m}")
        if self.noise_std_m < 0 or self.noise_std_relative < 0:
            raise ValueError("noise_std_m and noise_std_relative must be >= 0")
        if int(self.cone_pixels) != self.cone_pixels or self.cone_pixels < 1:
            raise ValueError(f"cone_pixels must be a positive integer, got {self.cone_pixels}")
        if not 0 < self.fov_deg < 170:
            raise ValueError(f"fov_deg must be in (0, 170), got {self.fov_deg}")
        if not 0 <= self.dropout_probability <= 1:
            raise ValueError(f"dropout_probability must be in [0, 1], got {self.dropout_probability}")
        for w in self.dropout_windows:
            if len(w) != 2 or not w[1] > w[0]:
                raise ValueError(f"dropout_windows entries must be (t_start, t_end) with t_end > t_start, got {w}")

    def camera(self) -> DepthRenderCamera:
        """The depth camera that renders the ray (or cone)."""
        n = int(self.cone_pixels)
        if n == 1:
            info = CameraInfo(1, 1, 200.0, 200.0, 0.5, 0.5)  # a 1x1 CameraInfo by fov is rejected
        else:
            info = CameraInfo(n, n, np.radians(self.fov_deg))
        # Geometry nearer than the clipping plane is not drawn: with the plane at the minimum
        # range (5 mm) a palm 2 mm from the object saw through it (the far side, 0.2 m away in a
        # test). The plane sits just beyond the palm's own silicone pad (its face is 1 mm in
        # front of the sensor), so the sensor never sees its own hand and reads "too close"
        # from 2 mm on; nearer than that it cannot tell.
        near = 0.002
        core = RenderCameraCore(self.renderer_name, info, ClippingRange(near, self.max_range_m * 1.5), RigidTransform())
        return DepthRenderCamera(core, DepthRange(near * 1.01, self.max_range_m * 1.4))


class DistanceSensor(LeafSystem):
    """Range reading from a rendered depth patch, with range limits, noise and dropouts.

    Ports
    -----
    input ``depth_image`` (abstract ``ImageDepth32F``): from an ``RgbdSensor`` on the sensor frame.
    output ``distance`` (1,): measured distance along the ray, m. Out of range: ``max_range_m``;
        on a dropout the last reading is held.
    output ``status`` (1,): ``STATUS_OK`` 0, ``STATUS_OUT_OF_RANGE`` 1 (beyond the maximum or no
        return), ``STATUS_DROPOUT`` 2, ``STATUS_TOO_CLOSE`` 3 (nearer than the minimum range:
        the distance reads ``min_range_m``, an upper bound of the true one).
    output ``true_distance`` (1,): the rendered distance before noise (inf if nothing is hit).
    """

    def __init__(self, params: DistanceSensorParams | None = None):
        super().__init__()
        self.params = p = params or DistanceSensorParams()
        p.validate()
        self._noise = CounterNoise(p.seed, 0x546F46, 1)
        self._drop = CounterNoise(p.seed, 0x44524F50, 1, kind="uniform")
        self._in = self.DeclareAbstractInputPort("depth_image", Value[ImageDepth32F]())
        self._dist = self.DeclareDiscreteState([p.max_range_m])
        self._status = self.DeclareDiscreteState([STATUS_OUT_OF_RANGE])
        self._true = self.DeclareDiscreteState([np.inf])
        self.DeclarePeriodicDiscreteUpdateEvent(1.0 / p.rate_hz, 0.0, self._update)
        self.DeclareStateOutputPort("distance", self._dist)
        self.DeclareStateOutputPort("status", self._status)
        self.DeclareStateOutputPort("true_distance", self._true)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p = self.params
        t = context.get_time()
        k = int(round(t * p.rate_hz))
        if any(a <= t < b for a, b in p.dropout_windows) or (
                p.dropout_probability > 0 and self._drop.at(k)[0] < p.dropout_probability):
            discrete_state.set_value(self._status, [STATUS_DROPOUT])
            return  # distance keeps its last value; no render is needed
        depth = np.asarray(self._in.Eval(context).data, float).ravel()
        finite = depth[np.isfinite(depth) & (depth > 0)]
        # 0 is the renderer's "nearer than the depth range" (under 0.1 mm: the sensor touches)
        d_true = 0.0 if np.any(depth == 0) else float(finite.min()) if finite.size else np.inf
        d = d_true + (p.noise_std_m + p.noise_std_relative * min(d_true, p.max_range_m)) * self._noise.at(k)[0]
        if d < p.min_range_m:
            discrete_state.set_value(self._dist, [p.min_range_m])
            discrete_state.set_value(self._status, [STATUS_TOO_CLOSE])
        elif not np.isfinite(d) or d > p.max_range_m:
            discrete_state.set_value(self._dist, [p.max_range_m])
            discrete_state.set_value(self._status, [STATUS_OUT_OF_RANGE])
        else:
            discrete_state.set_value(self._dist, [d])
            discrete_state.set_value(self._status, [STATUS_OK])
        discrete_state.set_value(self._true, [d_true])


def ensure_renderer(scene_graph, name: str = DEFAULT_RENDERER) -> None:
    """Add a headless VTK renderer called ``name`` to ``scene_graph`` unless it has one."""
    if not scene_graph.HasRenderer(name):
        scene_graph.AddRenderer(name, MakeRenderEngineVtk(RenderEngineVtkParams()))


def add_distance_sensor(builder: DiagramBuilder, plant, scene_graph, frame: Frame,
                        params: DistanceSensorParams | None = None,
                        name: str = "distance_sensor", query_port=None) -> DistanceSensor:
    """Add the depth ray on ``frame`` (its +z is the ray, e.g. the palm's ``"tof_sensor"``).

    Adds a VTK renderer to ``scene_graph`` if it has none of ``params.renderer_name`` (before
    the first context is made). ``query_port``: the scene graph's query output as seen from
    ``builder`` (e.g. the station's exported ``query_object``); default the scene graph's own.
    """
    p = params or DistanceSensorParams()
    ensure_renderer(scene_graph, p.renderer_name)
    frame_id = plant.GetBodyFrameIdOrThrow(frame.body().index())
    rgbd = builder.AddNamedSystem(name + "_depth", RgbdSensor(frame_id, frame.GetFixedPoseInBodyFrame(), p.camera()))
    builder.Connect(query_port or scene_graph.get_query_output_port(), rgbd.query_object_input_port())
    sensor = builder.AddNamedSystem(name, DistanceSensor(p))
    builder.Connect(rgbd.depth_image_32F_output_port(), sensor.GetInputPort("depth_image"))
    return sensor
