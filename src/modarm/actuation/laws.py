"""The actuator and sensor laws, written once for the plain and the compiled loop.

Every function here is ``numba.extending.register_jitable``: called from Python it is
plain Python (the reference loop), called from an ``@njit`` kernel numba compiles the
same source (the fast loop). Arrays follow the named layouts of
:mod:`modarm.actuation.layout` (``P`` parameters, ``S`` state, ``C`` settings).

Per joint i, with the controller's command u (N.m), the drive's effort limit
tau_max, its no-load speed qd_max, the control period T_s and the step h::

    saturation            sat(u) = min(max(u, -tau_max), tau_max)
    computation delay     the drive tracks sat(u_{k-1}) over [t_k, t_{k+1}) (u_{-1} = 0)
    zero-order hold       the target is constant between control instants
    first-order lag       tau <- tau + alpha (target - tau) per step,
                          alpha = 1 - exp(-h / T_tau)  (the exact solution of
                          T_tau dtau/dt = target - tau over one step of constant target);
                          with continuous control dtau/dt = (sat(u) - tau) / T_tau is a
                          state of the closed loop (:func:`lag_rate`), integrated by RK4
    speed-torque line     in the direction of motion |tau| <= tau_max (1 - |qd| / qd_max)^+
    encoder               q_s = delta floor((q + n_j) / delta + 1/2), delta = 2 pi / counts
    velocity estimate     v_j = (q_s,j - q_s,j-1) / T_s,
                          qd_s,j = qd_s,j-1 + beta (v_j - qd_s,j-1), beta = 1 - exp(-T_s / T_f)

(n_j the seeded noise of instant j). The applied torque never exceeds tau_max: the
lag is a convex combination of saturated targets and of its start value 0, and the
speed-torque line only lowers it.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from modarm.actuation.layout import (
    C_DELAY,
    C_DIFFERENCE,
    C_NOISE,
    P_FILTER,
    P_LAG,
    P_LIMIT,
    P_PERIOD,
    P_QSTEP,
    P_VMAX,
    S_APPLIED,
    S_CMD,
    S_PENDING,
    S_Q,
    S_Q_PREV,
    S_QD,
    S_TARGET,
    S_TAU,
)

# --- scalar laws --------------------------------------------------------------------------------


@register_jitable
def saturate(u, limit):
    """sat(u) = min(max(u, -limit), limit) [N.m]; u itself when |u| <= limit (NaN passes)."""
    if u > limit:
        return limit
    if u < -limit:
        return -limit
    return u


@register_jitable
def speed_torque(tau, qd, limit, vmax):
    """The speed-torque line of the drive: motoring torque <= limit (1 - |qd| / vmax)^+.

    Torque opposing the motion (braking) keeps the full limit. vmax = +inf or
    limit = +inf: tau unchanged.
    """
    if math.isinf(vmax) or math.isinf(limit):
        return tau
    if tau * qd <= 0.0:
        return tau
    cap = limit * (1.0 - abs(qd) / vmax)
    if cap < 0.0:
        cap = 0.0
    if tau > cap:
        return cap
    if tau < -cap:
        return -cap
    return tau


@register_jitable
def lag(tau, target, alpha):
    """One step of the first-order lag: tau + alpha (target - tau); target when alpha >= 1."""
    if alpha >= 1.0:
        return target
    return tau + alpha * (target - tau)


@register_jitable
def lag_rate(tau, target, rate):
    """dtau/dt = (target - tau) / T_tau [N.m/s], rate = 1 / T_tau [1/s] (continuous lag)."""
    return rate * (target - tau)


@register_jitable
def quantise(q, delta):
    """The encoder reading delta floor(q / delta + 1/2) [rad] (q itself when delta = 0)."""
    if delta <= 0.0:
        return q
    return delta * math.floor(q / delta + 0.5)


@register_jitable
def filtered_difference(qd_prev, q_new, q_old, period, beta):
    """qd_prev + beta ((q_new - q_old) / period - qd_prev) [rad/s] (beta = 1: raw difference)."""
    v = (q_new - q_old) / period
    if beta >= 1.0:
        return v
    return qd_prev + beta * (v - qd_prev)


# --- per-joint updates on the named layout ------------------------------------------------------


@register_jitable
def sense_joint(S, P, C, i, j, q, qd, noise):
    """Sensor update of joint i at control instant j from the true q, qd [rad, rad/s].

    Writes S[S_Q, i] (quantised, noisy position), S[S_QD, i] (true qd, or the filtered
    difference of the sensed positions; at j = 0 the initial estimate is kept) and
    S[S_Q_PREV, i].
    """
    x = q
    if C[C_NOISE] != 0:
        x = q + noise[j, i]
    qs = quantise(x, P[P_QSTEP, i])
    if C[C_DIFFERENCE] != 0:
        if j > 0:
            S[S_QD, i] = filtered_difference(
                S[S_QD, i], qs, S[S_Q, i], P[P_PERIOD, i], P[P_FILTER, i]
            )
    else:
        S[S_QD, i] = qd
    S[S_Q_PREV, i] = S[S_Q, i]
    S[S_Q, i] = qs


@register_jitable
def command_joint(S, P, C, i, u):
    """The controller's command u [N.m] at a control instant: delay, then saturation."""
    S[S_CMD, i] = u
    if C[C_DELAY] != 0:
        S[S_TARGET, i] = saturate(S[S_PENDING, i], P[P_LIMIT, i])
        S[S_PENDING, i] = u
    else:
        S[S_TARGET, i] = saturate(u, P[P_LIMIT, i])


@register_jitable
def apply_joint(S, P, i, qd):
    """The torque applied over the coming integrator step [N.m] (lag, speed-torque line)."""
    S[S_TAU, i] = lag(S[S_TAU, i], S[S_TARGET, i], P[P_LAG, i])
    S[S_APPLIED, i] = speed_torque(S[S_TAU, i], qd, P[P_LIMIT, i], P[P_VMAX, i])
    return S[S_APPLIED, i]


@register_jitable
def continuous_joint(P, i, u, qd):
    """Continuous control: the applied torque sat(u) on the speed-torque line [N.m]."""
    return speed_torque(saturate(u, P[P_LIMIT, i]), qd, P[P_LIMIT, i], P[P_VMAX, i])
