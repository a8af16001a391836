"""Conventional sequential control: modes, constant-speed drive, co-contraction switch (fast)."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_prosthesis.systems.sequential_control import (
    CscMode, SequentialControlParams, SequentialController,
)
from drake_prosthesis.systems.display import HandState


class Rig:
    def __init__(self, **kw):
        self.c = SequentialController(SequentialControlParams(**kw))
        self.sim = Simulator(self.c)
        self.ctx = self.sim.get_mutable_context()
        self.inputs = dict(emg_active=[0, 0], command_counts=[0, 0, 0])
        self.step(0.02)

    def step(self, dt, **kw):
        self.inputs.update(kw)
        for k, v in self.inputs.items():
            self.c.GetInputPort(k).FixValue(self.ctx, np.asarray(v, float))
        self.sim.AdvanceTo(self.ctx.get_time() + dt)
        return self

    def co(self):
        c = list(self.inputs["command_counts"])
        c[2] += 1
        return self.step(0.02, command_counts=c)

    def out(self, name):
        return np.asarray(self.c.GetOutputPort(name).Eval(self.ctx))


def test_hand_mode_closes_and_opens_at_constant_speed_while_active():
    r = Rig(hand_speed=1.0)
    assert r.out("mode")[0] == CscMode.HAND
    r.step(0.3, emg_active=[1, 0])
    assert r.out("hand_command")[1] == pytest.approx(0.3, abs=0.02)
    assert r.out("hand_command")[0] == r.out("hand_command")[1]  # thumb with the fingers
    r.step(0.5, emg_active=[0, 0])
    assert r.out("hand_command")[1] == pytest.approx(0.3, abs=0.02)  # released: stays
    r.step(0.2, emg_active=[0, 1])
    assert r.out("hand_command")[1] == pytest.approx(0.1, abs=0.02)
    r.step(1.0)
    assert r.out("hand_command")[1] == 0.0  # clamped open
    assert r.out("hand_command")[2] == 0.0  # the wrist did not move in hand mode


def test_co_contraction_switches_to_wrist_mode_and_back():
    r = Rig(wrist_speed=1.0, extensor_wrist_sign=-1.0)
    r.co()
    assert r.out("mode")[0] == CscMode.WRIST and r.out("mode_switches")[0] == 1
    r.step(0.4, emg_active=[0, 1])
    assert r.out("hand_command")[2] == pytest.approx(-0.4, abs=0.02)  # extensor: clockwise
    assert r.out("hand_command")[1] == 0.0  # the hand did not close in wrist mode
    r.step(0.2, emg_active=[1, 0])
    assert r.out("hand_command")[2] == pytest.approx(-0.2, abs=0.02)
    r.step(5.0)
    r.step(0.02, emg_active=[0, 0]).co()
    assert r.out("mode")[0] == CscMode.HAND and r.out("mode_switches")[0] == 2


def test_wrist_is_limited_to_its_range():
    r = Rig(wrist_speed=2.0)
    r.co().step(3.0, emg_active=[1, 0])
    assert abs(r.out("hand_command")[2]) == pytest.approx(math.pi / 2)


def test_no_mode_feedback_and_holding_is_what_the_user_sees():
    travel = (1.0, 4.5)
    r = Rig(travel_turns=travel)
    r.c.GetInputPort("motor_state").FixValue(r.ctx, np.zeros(6))
    r.co()  # wrist mode: the display does not say so
    assert r.out("display")[0] == HandState.IDLE
    r.co()
    # fingers blocked at 40 % closure, not moving: the target may lead by max_lead only
    blocked = np.array([0.3, 0.4 * travel[1], 0.25, 0, 0, 0])
    r.c.GetInputPort("motor_state").FixValue(r.ctx, blocked)
    r.step(1.0, emg_active=[1, 0])
    assert r.out("hand_command")[1] == pytest.approx(0.4 + 0.15, abs=1e-6)
    assert r.out("display")[0] == HandState.HOLDING
    r.step(0.05, emg_active=[0, 1])  # opening starts at once
    assert r.out("hand_command")[1] < 0.55


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="hand_speed"):
        SequentialControlParams(hand_speed=0).validate()
    with pytest.raises(ValueError, match="effort_limit"):
        SequentialControlParams(effort_limit=2).validate()
