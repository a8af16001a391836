"""Conventional sequential control (CSC) of a two-site myoelectric hand (thesis 5.4.2).

Two modes drive the wrist rotation and the hand respectively (Farina et al. 2014):

* **hand mode**: the flexor closes the hand (thumb and fingers together), the extensor opens it,
  at constant speed while the electrode is active;
* **wrist mode**: the extensor turns the hand clockwise, the flexor counter-clockwise, at
  constant speed while active;
* a **co-contraction** (both muscles at once) switches the mode.

As in commercial hands there is **no mode feedback** to the user: the ``display`` output only
reports what the user can see of the hand (closing, opening, holding an object), never the
mode; the mode output is for logging. Because the decoder needs a short window to tell a
co-contraction from a single contraction, the first muscle of a co-contraction may move the
hand briefly -- the unintended motions around mode switches the study observed.

The closure command is a position target that moves at constant speed; with the motor state
connected, it never leads the measured closure by more than ``max_lead`` (a blocked finger
makes the command wait, as a velocity-controlled commercial hand's motor stalls), so opening
starts at once when the extensor takes over. While the target leads the stalled fingers the
motors push with ``effort_limit`` of their stall current: the grasp force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from pydrake.systems.framework import Context, DiscreteValues, LeafSystem

from drake_prosthesis.systems.display import HandState


class CscMode(IntEnum):
    HAND = 0
    WRIST = 1


@dataclass
class SequentialControlParams:
    """Parameters of :class:`SequentialController`.

    Attributes
    ----------
    period : float
        Update period, s.
    hand_speed : float
        Closing / opening speed of the target, relative closure per s (1 / 0.73 s would be
        the hand's fastest closing; commercial hands drive slower for control).
    wrist_speed : float
        Wrist rotation speed, rad/s.
    wrist_limit : float
        |wrist angle| limit, rad (the wrist range is +/-90 deg).
    extensor_wrist_sign : float
        Sign of the wrist angle change when the extensor is active in wrist mode (clockwise seen
        by the user; the flexor turns the other way).
    effort_limit : float
        Motor effort limit (fraction of the stall current) of thumb and fingers: the grasp force.
    max_lead : float
        Largest lead of the closure target over the measured finger closure (relative).
    travel_turns : tuple of float
        Thumb and finger motor travel (turns from open to closed) to read ``motor_state``.
    stall_speed : float
        Finger closure speed below which the hand counts as stopped, relative closure per s.
    initial_mode : CscMode
    """

    period: float = 0.01
    hand_speed: float = 1.0
    wrist_speed: float = 1.5
    wrist_limit: float = math.pi / 2
    extensor_wrist_sign: float = -1.0
    effort_limit: float = 1.0
    max_lead: float = 0.15
    travel_turns: tuple[float, float] = (1.0, 1.0)
    stall_speed: float = 0.05
    initial_mode: CscMode = CscMode.HAND

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        for name in ("period", "hand_speed", "wrist_speed", "wrist_limit", "max_lead", "stall_speed"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"SequentialControlParams.{name} must be > 0, got {v}")
        if not 0 <= self.effort_limit <= 1:
            raise ValueError(f"SequentialControlParams.effort_limit must be in [0, 1], got {self.effort_limit}")
        if self.extensor_wrist_sign not in (-1.0, 1.0):
            raise ValueError("SequentialControlParams.extensor_wrist_sign must be +1 or -1")
        if len(self.travel_turns) != 2 or min(self.travel_turns) <= 0:
            raise ValueError(f"SequentialControlParams.travel_turns must be two positive numbers, got {self.travel_turns}")


# state layout
_MODE, _CLOSURE, _WRIST, _SEEN_CO, _DISPLAY, _SWITCHES = range(6)


class SequentialController(LeafSystem):
    """Two-mode sequential EMG control (CSC).

    Input ports
    -----------
    emg_active : (2,) EMG decoder ``active`` (flexor, extensor).
    command_counts : (3,) EMG decoder counts; the third (co-contractions) switches the mode.
    motor_state : (6,) optional, the station's motor positions (turns) and velocities.

    Output ports
    ------------
    hand_command : (3,) [thumb closure, finger closure, wrist angle rad] -> station.
    effort_limit : (3,) -> station ``motor_effort_limit``.
    mode : (1,) :class:`CscMode` (not shown to the user).
    display : (2,) what the user sees: [``HandState`` code (IDLE, CLOSING, OPENING, HOLDING), 1].
    mode_switches : (1,) co-contractions that switched the mode.
    """

    def __init__(self, params: SequentialControlParams | None = None):
        super().__init__()
        self.params = p = params or SequentialControlParams()
        p.validate()
        self._active = self.DeclareVectorInputPort("emg_active", 2)
        self._counts = self.DeclareVectorInputPort("command_counts", 3)
        self._motor = self.DeclareVectorInputPort("motor_state", 6)
        self._s = self.DeclareDiscreteState(np.array([p.initial_mode, 0.0, 0.0, -1.0, HandState.IDLE, 0.0]))
        self._hand = self.DeclareDiscreteState(np.zeros(3))
        self._eff = self.DeclareDiscreteState(np.array([1.0, 1.0, 1.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(p.period, 0.0, self._update)
        self.DeclareStateOutputPort("hand_command", self._hand)
        self.DeclareStateOutputPort("effort_limit", self._eff)
        ticket = {self.discrete_state_ticket(self._s)}
        self.DeclareVectorOutputPort("mode", 1, lambda c, o: o.SetAtIndex(
            0, c.get_discrete_state(self._s).GetAtIndex(_MODE)), prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("display", 2, lambda c, o: o.SetFromVector(
            [c.get_discrete_state(self._s).GetAtIndex(_DISPLAY), 1.0]), prerequisites_of_calc=ticket)
        self.DeclareVectorOutputPort("mode_switches", 1, lambda c, o: o.SetAtIndex(
            0, c.get_discrete_state(self._s).GetAtIndex(_SWITCHES)), prerequisites_of_calc=ticket)

    def _update(self, context: Context, discrete_state: DiscreteValues) -> None:
        p = self.params
        s = context.get_discrete_state(self._s).get_value().copy()
        a = np.asarray(self._active.Eval(context), float)
        counts = np.asarray(self._counts.Eval(context), float)
        flexor = bool(np.isfinite(a[0]) and a[0] > 0.5)
        extensor = bool(np.isfinite(a[1]) and a[1] > 0.5)
        co = float(counts[2]) if np.isfinite(counts[2]) else s[_SEEN_CO]
        if s[_SEEN_CO] < 0:
            s[_SEEN_CO] = co
        if co > s[_SEEN_CO]:  # a co-contraction switches the mode
            s[_MODE] = CscMode.WRIST if s[_MODE] == CscMode.HAND else CscMode.HAND
            s[_SEEN_CO] = co
            s[_SWITCHES] += 1
        dt = p.period
        drive = (1.0 if flexor else 0.0) - (1.0 if extensor else 0.0)
        if flexor and extensor:
            drive = 0.0  # co-contraction itself moves nothing
        measured, speed = None, None
        if self._motor.HasValue(context):
            m = np.asarray(self._motor.Eval(context), float)
            if np.all(np.isfinite(m)):
                measured = m[1] / p.travel_turns[1]
                speed = m[4] / p.travel_turns[1]
        if s[_MODE] == CscMode.HAND:
            c = s[_CLOSURE] + drive * p.hand_speed * dt
            if measured is not None:
                c = min(c, max(measured, 0.0) + p.max_lead)
            s[_CLOSURE] = min(max(c, 0.0), 1.0)
        else:
            w = s[_WRIST] + (p.extensor_wrist_sign * (1.0 if extensor and not flexor else 0.0)
                             - p.extensor_wrist_sign * (1.0 if flexor and not extensor else 0.0)) * p.wrist_speed * dt
            s[_WRIST] = min(max(w, -p.wrist_limit), p.wrist_limit)
        # What the user sees of the hand (no mode display).
        code = HandState.IDLE
        moving_hand = s[_MODE] == CscMode.HAND and drive != 0.0
        if measured is not None and s[_CLOSURE] - measured > 0.05 and measured > 0.05 \
                and abs(speed) < p.stall_speed:
            code = HandState.HOLDING  # the fingers stopped on something short of the target
        elif moving_hand:
            code = HandState.CLOSING if drive > 0 else HandState.OPENING
        s[_DISPLAY] = code
        discrete_state.set_value(self._s, s)
        discrete_state.set_value(self._hand, [s[_CLOSURE], s[_CLOSURE], s[_WRIST]])
        discrete_state.set_value(self._eff, [p.effort_limit, p.effort_limit, 1.0])
