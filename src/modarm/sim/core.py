"""The closed-loop right-hand side F(t, x), written once for the plain and the compiled path.

Closed-loop state x = [q (n), qd (n), z (m)]::

    measurement  (q_m, qd_m) = sense(x)               SENSOR HOOK   (:func:`sense`)
    command      u = controller(t, q_m, qd_m, z), zdot (:func:`controller_command`)
    torque       tau = u - (b qd + c sgn(qd))          ACTUATOR HOOK (:func:`applied_torque`)
    plant        qdd = ABA(q, qd, tau)                 (:mod:`modarm.sim.plant_eval`)
    F(t, x)    = [qd, qdd, zdot]                       (:func:`derivative`)

The two hooks are the one place where the state becomes what the controller measures and
where the controller's command becomes the torque on the plant; an actuator / sensor
layer goes there. Like :mod:`modarm.control.law`, every function is plain Python when
called from Python and compiled when called from ``@njit`` code (the driver is compiled
without reference counting, see :mod:`modarm.sim.compiled`).

Named layouts:

* :class:`ControllerTables` - which controller (``CTRL_*``) and its parameters;
* :class:`Work` - the buffers of one run: x, the RK4 stage state y, k1..k4, u, tau,
  the measurement ``meas`` = [q_m, qd_m] and the computed-torque acceleration ``acmd``;
* the reference row ``ref`` of a time t: [y_r (n), yd_r (n), ydd_r (n)].
"""

from __future__ import annotations

from typing import NamedTuple

from numba.extending import register_jitable

from modarm.actuation.hooks import actuator_rates, actuator_torque, measure
from modarm.control.law import ct_acceleration, joint_law, pd_law, sgn
from modarm.sim.plant_eval import forward_dynamics, inverse_dynamics

CTRL_FUZZY = 0
"""The decentralized adaptive fuzzy controller (eq. 14, 26-29)."""
CTRL_PD = 1
"""Decentralized PD, tau_i = -Kp e_i0 - Kd ed_i0."""
CTRL_CT = 2
"""Computed torque with the exact model, tau = RNEA(q, qd, ydd_r - Kd ed - Kp e) - friction."""


class ControllerTables(NamedTuple):
    """A controller for the core.

    Attributes:
        kind: CTRL_FUZZY, CTRL_PD or CTRL_CT.
        gains: the fuzzy law's gains row (:mod:`modarm.control.law` ``G_*``).
        fuzzy: :class:`~modarm.control.law.FuzzyTables`. scratch: its
            :class:`~modarm.control.law.LawScratch`.
        joint_state: length m_i of one joint's adaptive state z_i (0 for the baselines).
        kp, kd: baseline gains [N.m/rad], [N.m.s/rad] (or [1/s^2], [1/s] for CT).
    """

    kind: int
    gains: object
    fuzzy: object
    scratch: object
    joint_state: int
    kp: float
    kd: float


class Work(NamedTuple):
    """Buffers of one run (numpy arrays compiled, Python lists plain).

    Attributes:
        x: the state [q, qd, z] (ns,). y: an RK4 stage state (ns,).
        k: (4, ns) the stage derivatives k1..k4 of RK4 (rows 0..3); in SAMPLED mode
            k[0][2n:] holds the held zdot of the current sample.
        u: the controller's command (n,) [N.m]. tau: the torque on the plant (n,) [N.m].
        meas: the measurement [q_m, qd_m] (2n,). acmd: computed torque's acceleration (n,).
        stiff: buffers of the stiff integrator (:func:`modarm.sim.stiff.buffer_rows` x 2n).
        act: the actuator / sensor layer of the run (:class:`modarm.actuation.hooks.Actuation`).
    """

    x: object
    y: object
    k: object
    u: object
    tau: object
    meas: object
    acmd: object
    stiff: object
    act: object


@register_jitable(forceinline=True)
def sense(plant, act, y, meas):
    """SENSOR HOOK: the controller's measurement [q_m, qd_m] from the state y: q, qd, or
    what the layer's sensors read at the last sample (:func:`modarm.actuation.hooks.measure`)."""
    measure(act, y, meas, plant.n)


@register_jitable(forceinline=True)
def friction(plant, i, qd):
    """Joint friction torque of joint i, -(b_i qd_i + c_i sgn(qd_i)) [N.m]."""
    return -(plant.damping[i] * qd + plant.coulomb[i] * sgn(qd))


@register_jitable(forceinline=True)
def applied_torque(plant, act, u, y, tau):
    """ACTUATOR HOOK: the torque on the plant from the command u: tau = drive(u) + friction(qd),
    drive(u) = u for the ideal profile (:func:`modarm.actuation.hooks.actuator_torque`)."""
    n = plant.n
    b, c = plant.damping, plant.coulomb
    for i in range(n):
        qd = y[n + i]
        tau[i] = actuator_torque(act, i, u[i], y, n) - (b[i] * qd + c[i] * sgn(qd))


@register_jitable(forceinline=True)
def joint_output(ct, n, i, meas, ref, y, dy):
    """Joint i's fuzzy law (u, s, f_hat, g_hat, p_hat) at the measurement ``meas``, the
    reference row ``ref`` and its block z_i of y (eq. 14, 26-29); its adaptive rates into
    dy (:func:`modarm.control.law.joint_law`)."""
    return joint_law(
        ct.gains,
        ct.fuzzy,
        ct.scratch,
        meas[i],
        meas[n + i],
        ref[i],
        ref[n + i],
        ref[2 * n + i],
        y,
        2 * n + i * ct.joint_state,
        dy,
    )


@register_jitable(forceinline=True)
def controller_command(ct, plant, ref, meas, y, u, dy, acmd):
    """u (n,) and the adaptive rates dy[2n:] at the measurement ``meas`` and reference row ``ref``.

    Joint i's fuzzy law sees meas[i], meas[n + i], its reference entries and its block
    z_i = y[2n + i m_i : 2n + (i + 1) m_i] only (decentralized).
    """
    n = plant.n
    if ct.kind == CTRL_FUZZY:
        for i in range(n):
            u[i] = joint_output(ct, n, i, meas, ref, y, dy)[0]
    elif ct.kind == CTRL_PD:
        for i in range(n):
            u[i] = pd_law(ct.kp, ct.kd, meas[i], meas[n + i], ref[i], ref[n + i])
    else:
        for i in range(n):
            acmd[i] = ct_acceleration(
                ct.kp, ct.kd, meas[i], meas[n + i], ref[i], ref[n + i], ref[2 * n + i]
            )
        inverse_dynamics(plant, meas, acmd, u)
        for i in range(n):
            u[i] = u[i] - friction(plant, i, meas[n + i])  # cancel the joint friction


@register_jitable
def derivative(plant, ct, w, ref, y, dy):
    """dy = F(t, y) = [qd, qdd, zdot] at the reference row ``ref`` of t; w.u = the command."""
    n = plant.n
    sense(plant, w.act, y, w.meas)
    controller_command(ct, plant, ref, w.meas, y, w.u, dy, w.acmd)
    actuator_rates(w.act, w.u, y, dy, n)  # act (issue 13): continuous torque-lag states
    applied_torque(plant, w.act, w.u, y, w.tau)
    forward_dynamics(plant, y, w.tau, dy)
    for i in range(n):
        dy[i] = y[n + i]


@register_jitable
def plant_derivative(plant, w, y, dy):
    """dy[:2n] = [qd, qdd] with the held command w.u (SAMPLED mode)."""
    n = plant.n
    applied_torque(plant, w.act, w.u, y, w.tau)
    forward_dynamics(plant, y, w.tau, dy)
    for i in range(n):
        dy[i] = y[n + i]
