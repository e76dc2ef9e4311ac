"""What the simulation core calls: the layer's arrays of one run and its four hooks.

The core (:mod:`modarm.sim.core`, :mod:`modarm.sim.driver`) holds one
:class:`Actuation` per run (``Work.act``) and calls, on the plain and the compiled path
alike (``register_jitable``):

* :func:`measure` where the controller's measurement is formed from the state;
* :func:`actuator_torque` where the controller's command becomes the torque on the
  plant (before the joint friction, which stays the plant's);
* :func:`actuator_rates` beside the controller's rates: with continuous control and a
  torque lag, the rates of the lag states (the last n entries of x, :func:`lag_initial`);
* in SAMPLED mode, :func:`at_sample` before the controller (sensors), :func:`after_command`
  after it (delay, saturation) and :func:`before_step` before each integrator step
  (torque lag, speed-torque line), with the state x of that instant.

For the ``ideal`` profile ``C[C_ACTIVE] = 0``: every hook is the identity, so a run is
the run without the layer, bit for bit.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba.extending import register_jitable

from modarm.actuation.laws import (
    apply_joint,
    command_joint,
    continuous_joint,
    lag_rate,
    saturate,
    sense_joint,
    speed_torque,
)
from modarm.actuation.layout import (
    C_ACTIVE,
    C_CLAG,
    C_SAMPLED,
    C_SUB,
    NC,
    NP,
    NS,
    P_LIMIT,
    P_RATE,
    P_VMAX,
    S_APPLIED,
    S_Q,
    S_QD,
    ActuatorPack,
)


class Actuation(NamedTuple):
    """The layer's arrays of one run (:mod:`modarm.actuation.layout`).

    Attributes:
        P: (NP, n) parameters. C: (NC,) settings. S: (NS, n) state (written by the run).
        noise: (count, n) scaled measurement noise.
    """

    P: np.ndarray
    C: np.ndarray
    S: np.ndarray
    noise: np.ndarray


def actuation_arrays(pack: ActuatorPack | None, n: int) -> Actuation:
    """The :class:`Actuation` of a packed profile, or the identity one (``pack`` None)."""
    if pack is None:
        return Actuation(
            np.zeros((NP, n)), np.zeros(NC, dtype=np.int64), np.zeros((NS, n)), np.zeros((1, n))
        )
    return Actuation(pack.P, pack.C.copy(), pack.state(), pack.noise)


def lag_initial(pack: ActuatorPack | None) -> np.ndarray:
    """The initial values of the states the layer adds to x: with continuous control and a
    torque lag, the lag's outputs tau_i(0) = 0 (n,) [N.m] (the drive starts at rest, as in
    the sampled mode); otherwise none (0,)."""
    if pack is None or not pack.C[C_CLAG]:
        return np.zeros(0)
    return np.zeros(pack.P.shape[1])


@register_jitable(inline="always")
def measure(act, y, meas, n):
    """The measurement [q_m, qd_m] (2n,): the sensed values of the last sample, or y."""
    if act.C[C_ACTIVE] != 0 and act.C[C_SAMPLED] != 0:
        for i in range(n):
            meas[i] = act.S[S_Q, i]
            meas[n + i] = act.S[S_QD, i]
    else:
        for i in range(2 * n):
            meas[i] = y[i]


@register_jitable(inline="always")
def actuator_torque(act, i, u, y, n):
    """The drive's torque on joint i [N.m] for the command u at the state y = [q, qd, ...]:
    u (ideal), the held torque (sampled), sat(u) or the lag state y[len(y) - n + i]
    (continuous) on the speed-torque line at qd = y[n + i]."""
    if act.C[C_ACTIVE] == 0:
        return u
    if act.C[C_SAMPLED] != 0:
        return act.S[S_APPLIED, i]
    if act.C[C_CLAG] != 0:
        P = act.P
        return speed_torque(y[len(y) - n + i], y[n + i], P[P_LIMIT, i], P[P_VMAX, i])
    return continuous_joint(act.P, i, u, y[n + i])


@register_jitable
def actuator_rates(act, u, y, dy, n):
    """Continuous torque lag: dy[j] = (sat(u_i) - y[j]) / T_tau for the lag state
    j = len(y) - n + i of each joint (nothing otherwise)."""
    if act.C[C_ACTIVE] != 0 and act.C[C_CLAG] != 0:
        P = act.P
        off = len(y) - n
        for i in range(n):
            dy[off + i] = lag_rate(y[off + i], saturate(u[i], P[P_LIMIT, i]), P[P_RATE, i])


@register_jitable
def at_sample(act, k, x, n):
    """Sensor update at the sample of step k from the true state x = [q, qd, ...]."""
    if act.C[C_ACTIVE] != 0:
        j = k // act.C[C_SUB]
        for i in range(n):
            sense_joint(act.S, act.P, act.C, i, j, x[i], x[n + i], act.noise)


@register_jitable
def after_command(act, u):
    """The controller's command u (n,) enters the drive (delay, saturation)."""
    if act.C[C_ACTIVE] != 0:
        for i in range(act.S.shape[1]):
            command_joint(act.S, act.P, act.C, i, u[i])


@register_jitable
def before_step(act, x, n):
    """The torque over the coming integrator step (lag, speed-torque line at qd = x[n:2n])."""
    if act.C[C_ACTIVE] != 0:
        for i in range(n):
            apply_joint(act.S, act.P, i, x[n + i])
