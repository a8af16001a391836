"""Cascaded position/velocity motor control of the prosthesis (thesis section 5.2).

Thesis 5.2: a PI position controller (K_P = 0.5, K_I = 1e-6) feeds a P velocity controller
(K_P = 100); the velocity command is capped at 4.25 turns/s (thumb) and 6.37 turns/s (fingers).
Commands are relative closures in [0, 1] mapped onto the motor travel between the fully open and
fully closed hand.

The thesis gives the gains without units. We read the position loop as acting on the error in
motor *degrees* (output turns/s) and the velocity loop as acting on turns/s (output motor current
in mA). Under this reading the closing motion runs at the velocity cap until the last ~8 deg of
motor travel, so a full closure takes travel / cap = 0.73 s as published for the KIT hand, and the
loops are stable at the 1-2 ms control period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

# --- Thesis 5.2: the one place these numbers live. -----------------------------------------
POSITION_KP = 0.5
"""(turns/s) per degree of motor position error."""
POSITION_KI = 1e-6
"""(turns/s) per (degree * s) of integrated error."""
VELOCITY_KP = 100.0
"""mA per (turns/s) of velocity error."""
THUMB_VELOCITY_LIMIT = 4.25
"""turns/s."""
FINGER_VELOCITY_LIMIT = 6.37
"""turns/s."""
# Published figures of the female KIT hand (Weiner et al. 2022) used for calibration.
CLOSING_TIME_S = 0.73
GRASP_FORCE_N = 40.5


@dataclass(frozen=True)
class MotorParams:
    """One motor and its cascaded controller.

    Positions are in motor turns measured from the fully open hand; ``travel_turns`` is the
    distance to fully closed.
    """

    name: str
    velocity_limit: float
    """Cap of the velocity command, turns/s."""
    travel_turns: float
    """Motor turns from fully open to fully closed."""
    torque_constant: float
    """Drive output torque per motor current, N m / A (gearhead included)."""
    position_kp: float = POSITION_KP
    position_ki: float = POSITION_KI
    velocity_kp: float = VELOCITY_KP
    current_limit_mA: float | None = None
    """Current limit; default velocity_kp * velocity_limit, the stall current when the position
    loop saturates (so the stall torque is what the calibration sets)."""
    integral_limit: float = 1.0e6
    """Clamp of the integrated position error, deg s (anti-windup backstop)."""

    @property
    def current_limit(self) -> float:
        if self.current_limit_mA is not None:
            return self.current_limit_mA
        return self.velocity_kp * self.velocity_limit

    @property
    def stall_torque(self) -> float:
        """Drive output torque at the current limit, N m."""
        return self.torque_constant * self.current_limit * 1e-3

    @property
    def closing_time(self) -> float:
        """Time to travel the full range at the velocity cap, s."""
        return self.travel_turns / self.velocity_limit

    def validate(self) -> None:
        for name in ("velocity_limit", "travel_turns", "torque_constant", "velocity_kp"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"motor {self.name!r}: {name} must be positive, got {value}")
        if self.position_kp <= 0 or self.position_ki < 0:
            raise ValueError(f"motor {self.name!r}: position gains must be positive")


def _default_travel(cap: float) -> float:
    return CLOSING_TIME_S * cap


# Calibration of the torque constants (drive output, gearhead included): with 0.154 N m/A the
# default scenario's soup-can power grasp (66 mm cylinder) gave a total finger contact force of
# 25.5 N at stall (mean over the 3 s hold); scaled by 40.5 / 25.5 so the stall grasp force is the
# published 40.5 N
# (Weiner et al. 2022). The thumb is scaled by the same factor to keep the hand's force balance.
# tests/test_hand_core.py checks the result (40.5 N within 15 %).
_FORCE_CALIBRATION = GRASP_FORCE_N / 25.5


def thumb_motor(torque_constant: float = 0.13 * _FORCE_CALIBRATION) -> MotorParams:
    return MotorParams("thumb", THUMB_VELOCITY_LIMIT, _default_travel(THUMB_VELOCITY_LIMIT), torque_constant)


def finger_motor(torque_constant: float = 0.154 * _FORCE_CALIBRATION) -> MotorParams:
    return MotorParams("fingers", FINGER_VELOCITY_LIMIT, _default_travel(FINGER_VELOCITY_LIMIT), torque_constant)


def wrist_motor(torque_constant: float = 20.0) -> MotorParams:
    """Wrist rotator in the shaft. Thesis 5.2 gives no wrist numbers: the cap (0.5 turns/s of
    the wrist, 180 deg/s) and the stall torque (1 N m) are ours; travel 0.5 turns = -90..+90 deg."""
    return MotorParams("wrist", 0.5, 0.5, torque_constant)


class CascadedMotorController(LeafSystem):
    """Cascaded PI-position / P-velocity controller of one motor (thesis 5.2).

    Input ports
    -----------
    command : (1,) relative closure in [0, 1] (0 fully open, 1 fully closed). Values outside
        are clipped; a NaN command keeps the last valid target (the hand holds its posture).
    position : (1,) motor position, turns from fully open.
    velocity : (1,) motor velocity, turns/s.
    effort_limit : (1,) optional, fraction in [0, 1] of the current limit (grasp force by
        fragility); unconnected means 1.

    Output ports
    ------------
    torque : (1,) drive output torque, N m (a state output: computed at the last update).
    current : (1,) motor current, mA.
    velocity_command : (1,) output of the position loop, turns/s.

    The controller is discrete with period ``period`` (s); its outputs are held between updates.
    Anti-windup: the integrator is frozen while the velocity command is saturated or the
    current is at its limit in the direction of the error.
    """

    def __init__(self, params: MotorParams, period: float = 0.001):
        super().__init__()
        params.validate()
        if not period > 0:
            raise ValueError(f"period must be positive, got {period}")
        self.params = params
        self.period = period
        self.command_port = self.DeclareVectorInputPort("command", 1)
        self.position_port = self.DeclareVectorInputPort("position", 1)
        self.velocity_port = self.DeclareVectorInputPort("velocity", 1)
        self.effort_limit_port = self.DeclareVectorInputPort("effort_limit", 1)
        # state: [integral (deg s), torque (N m), current (mA), v_cmd (turns/s), target (turns)]
        self._state = self.DeclareDiscreteState(5)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareStateOutputPort("state", self._state)
        self.DeclareVectorOutputPort("torque", 1, self._calc_torque, prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("current", 1, self._calc_current, prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "velocity_command", 1, self._calc_vcmd, prerequisites_of_calc={self.xd_ticket()}
        )

    def _update(self, context, discrete_state):
        p = self.params
        x = context.get_discrete_state(self._state).get_value()
        integral, _, _, _, target = x
        c = self.command_port.Eval(context)[0]
        if math.isfinite(c):
            target = min(max(c, 0.0), 1.0) * p.travel_turns
        pos = self.position_port.Eval(context)[0]
        vel = self.velocity_port.Eval(context)[0]
        if self.effort_limit_port.HasValue(context):
            frac = self.effort_limit_port.Eval(context)[0]
            frac = min(max(frac, 0.0), 1.0) if math.isfinite(frac) else 1.0
        else:
            frac = 1.0
        error_deg = 360.0 * (target - pos)
        v_raw = p.position_kp * error_deg + p.position_ki * integral
        v_cmd = min(max(v_raw, -p.velocity_limit), p.velocity_limit)
        i_limit = p.current_limit * frac
        current = p.velocity_kp * (v_cmd - vel)
        current = min(max(current, -i_limit), i_limit)
        saturated = (v_cmd != v_raw) or (abs(current) >= i_limit and current * error_deg > 0)
        if not saturated:
            integral = min(max(integral + error_deg * self.period, -p.integral_limit), p.integral_limit)
        torque = p.torque_constant * current * 1e-3
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            [integral, torque, current, v_cmd, target]
        )

    def _calc_torque(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(1))

    def _calc_current(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(2))

    def _calc_vcmd(self, context, output):
        output.SetAtIndex(0, context.get_discrete_state(self._state).GetAtIndex(3))
