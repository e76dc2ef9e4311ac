"""The control laws, written once: plain Python when called from Python, compiled in numba.

Every function here is decorated with :func:`numba.extending.register_jitable`: called
from Python it is the plain function below (readable, steppable in a debugger), called
from an ``@njit`` function it is compiled into it. The simulation loop
(:mod:`modarm.sim.core`) calls them either way, so the plain and compiled paths run the
same law. The functions index their arguments element by element (``a[k]``), so they
take numpy arrays (compiled) or Python lists (plain path: faster element access).

The decentralized law of one joint i (:func:`joint_law`) receives only its own
measurement (q_i, qd_i), its own reference (y_ir, yd_ir, ydd_ir) and its own adaptive
state z_i = [theta_if (L_f), theta_ig (L_g), theta_ip (L_p)] (the block of the stacked z
starting at ``z0``). With e_i = [q_i - y_ir, qd_i - yd_ir] and s_i = e_i^T P_i B_i
(P_i from eq. 30)::

    f_hat_i = theta_if^T xi_f(q_i, qd_i)                                   (10)
    g_hat_i = theta_ig^T xi_g(q_i)                                         (11)
    p_hat_i = theta_ip^T xi_p(|s_i|)                                       (12)
    u_ia    = -B_i^T P_i e_i / r_i = -s_i / r_i                            (26)
    u_i     = [-sgn(s_i) p_hat_i - f_hat_i - K_i^T e_i + ydd_ir + u_ia] / g_hat_i   (14)
    thetad_if = eta_f s_i xi_f(q_i, qd_i)                                  (27)
    thetad_ig = eta_g s_i xi_g(q_i) u_i                                    (28)
    thetad_ip = eta_p |s_i| xi_p(|s_i|)                                    (29)

Exact semantics: sgn(0) = 0; eq. (14) divides by g_hat_i as is (a zero g_hat_i gives an
infinite torque, which the simulator's divergence check reports); no saturation.
The named deviations of :class:`~modarm.control.params.RobustModification` (entries
``G_G_MIN`` / ``G_PROJECTION``, ``G_DEAD_ZONE``, ``G_SIGMA`` of the gains row) change
the laws only when switched on:

* projection (g_min): the division uses max(g_hat_i, g_min) and, while
  g_hat_i <= g_min, the part of thetad_ig that would lower g_hat_i is projected out;
* dead zone: no theta_p adaptation while |s_i| <= dead_zone;
* sigma-modification: thetad_ip = eta_p (|s_i| xi_p - sigma theta_ip).

Fuzzy basis (eq. 10-12): the kernels of :mod:`modarm.fuzzy.kernels`.

Baselines: :func:`pd_law` (decentralized PD) and :func:`ct_acceleration` (the
acceleration command of computed torque; the torque is RNEA at that acceleration,
:mod:`modarm.sim.plant_eval`).
"""

from __future__ import annotations

from numba.extending import register_jitable

from modarm.fuzzy.kernels import (
    basis_1d,
    basis_f,
    divide,
    membership_grades,
    weighted_sum,
)

# --- one joint's scalar parameters: the gains row (GAINS_SIZE entries) -------------------------
G_K1 = 0  # K_i[0] of eq. (14)
G_K2 = 1  # K_i[1]
G_P12 = 2  # P_i[0, 1] of eq. (30): s_i = p12 e_i0 + p22 e_i1
G_P22 = 3  # P_i[1, 1]
G_R = 4  # r_i of eq. (26)
G_ETA_F = 5  # eta_f of eq. (27)
G_ETA_G = 6  # eta_g of eq. (28)
G_ETA_P = 7  # eta_p of eq. (29)
G_G_MIN = 8  # projection bound g_min (used when G_PROJECTION is 1)
G_DEAD_ZONE = 9  # dead zone on |s_i| of the theta_p law (0 = off)
G_SIGMA = 10  # sigma-modification gain (0 = off)
G_PROJECTION = 11  # 1.0: projection keeping g_hat_i >= g_min on; 0.0: off
GAINS_SIZE = 12


@register_jitable(forceinline=True)
def sgn(x):
    """sgn(x) with sgn(0) = 0."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@register_jitable(forceinline=True)
def joint_law(g, fz, sc, q, qd, y, yd, ydd, z, z0, dz):
    """u_i (14) and d z_i / dt (27)-(29) of one joint; see the module docstring.

    Args:
        g: the gains row (G_* entries). fz: :class:`FuzzyTables`. sc: :class:`LawScratch`.
        q, qd: this joint's measurement q_i [rad], qd_i [rad/s].
        y, yd, ydd: this joint's reference y_ir [rad], yd_ir [rad/s], ydd_ir [rad/s^2].
        z, z0: z_i = z[z0 : z0 + R + m_q + m_s] = [theta_f, theta_g, theta_p].
        dz: receives d z_i / dt at the same positions dz[z0 : ...].

    Returns:
        (u_i [N.m], s_i, f_hat_i, g_hat_i, p_hat_i).
    """
    xi_f, mu_q, mu_qd, mu_s = sc.xi_f, sc.mu_q, sc.mu_qd, sc.mu_s
    nr = len(xi_f)
    mq = len(mu_q)
    ms = len(mu_s)
    tf = z0
    tg = z0 + nr
    tp = z0 + nr + mq
    e0 = q - y
    e1 = qd - yd
    s = g[G_P12] * e0 + g[G_P22] * e1
    abs_s = abs(s)
    membership_grades(fz.q, q, mu_q)
    membership_grades(fz.qd, qd, mu_qd)
    membership_grades(fz.s, abs_s, mu_s)
    basis_f(fz, q, qd, sc)
    f_hat = weighted_sum(z, tf, xi_f, nr)  # (10)
    basis_1d(fz.q, q, mu_q)
    g_hat = weighted_sum(z, tg, mu_q, mq)  # (11)
    basis_1d(fz.s, abs_s, mu_s)
    p_hat = weighted_sum(z, tp, mu_s, ms)  # (12)
    u_a = -s / g[G_R]  # (26)
    proj = g[G_PROJECTION] != 0.0
    g_min = g[G_G_MIN]
    g_div = g_hat if not proj or g_hat >= g_min else g_min
    u = divide(-sgn(s) * p_hat - f_hat - (g[G_K1] * e0 + g[G_K2] * e1) + ydd + u_a, g_div)  # (14)
    cf = g[G_ETA_F] * s
    for r in range(nr):
        dz[tf + r] = cf * xi_f[r]  # (27)
    cg = g[G_ETA_G] * s * u
    for k in range(mq):
        dz[tg + k] = cg * mu_q[k]  # (28)
    if proj and g_hat <= g_min:
        rate = 0.0
        nrm = 0.0
        for k in range(mq):
            rate += mu_q[k] * dz[tg + k]
            nrm += mu_q[k] * mu_q[k]
        if rate < 0.0:  # projection keeping g_hat >= g_min
            kk = rate / nrm
            for k in range(mq):
                dz[tg + k] = dz[tg + k] - kk * mu_q[k]
    eta_p = g[G_ETA_P]
    cp = eta_p * abs_s if abs_s > g[G_DEAD_ZONE] else 0.0
    sigma = g[G_SIGMA]
    if sigma > 0.0:  # (29) with sigma-modification
        cs = eta_p * sigma
        for k in range(ms):
            dz[tp + k] = cp * mu_s[k] - cs * z[tp + k]
    else:
        for k in range(ms):
            dz[tp + k] = cp * mu_s[k]  # (29)
    return u, s, f_hat, g_hat, p_hat


@register_jitable(forceinline=True)
def pd_law(kp, kd, q, qd, y, yd):
    """Decentralized PD: u_i = -Kp (q_i - y_ir) - Kd (qd_i - yd_ir) [N.m]."""
    return -kp * (q - y) - kd * (qd - yd)


@register_jitable(forceinline=True)
def ct_acceleration(kp, kd, q, qd, y, yd, ydd):
    """Computed torque's commanded acceleration v_i = ydd_ir - Kd ed_i - Kp e_i [rad/s^2]."""
    return ydd - kd * (qd - yd) - kp * (q - y)
