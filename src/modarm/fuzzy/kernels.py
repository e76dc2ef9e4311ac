"""Fuzzy-logic kernels of eq. (10)-(12): membership grades and normalised basis vectors.

Written once for the controller (:mod:`modarm.control.law`, compiled into the simulation
loop) and for :class:`~modarm.fuzzy.basis.FuzzyBasis` (fits, checks): every function is
:func:`numba.extending.register_jitable`, plain Python when called from Python and
compiled when called from ``@njit`` code; they index their arguments element by element,
so they take numpy arrays or Python lists.

xi_l = w_l / sum_m w_m with w_l the product of the rule's membership grades. Gaussian
grades of evenly spaced sets with equal widths come from one exponential
(:func:`membership_grades`); if every product underflows (sum <= 1e-300) a Gaussian xi
is recomputed in the log domain (a softmax of the log-grades), a triangular xi is set to
zero (no rule fires).
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba.extending import register_jitable

KIND_GAUSSIAN = 0
KIND_TRIANGULAR = 1

EXP_MAX = 709.0
"""exp(x) of larger x overflows a float64 (plain Python would raise)."""


class SetTable(NamedTuple):
    """The membership sets of one input (q_i, qd_i or |s_i|), flattened.

    Attributes:
        kind: KIND_GAUSSIAN or KIND_TRIANGULAR.
        centres: c_l, (m,). inv_widths: 1 / w_l, (m,).
        ratios: T_j = exp(-delta^2 / 2 - j delta^2), (m,) (uniform Gaussian recurrence).
        delta: spacing / width (uniform sets).
        uniform: 1 when the centres are evenly spaced with equal widths (recurrence used).
    """

    kind: int
    centres: object
    inv_widths: object
    ratios: object
    delta: float
    uniform: int


class FuzzyTables(NamedTuple):
    """The three fuzzy systems of one joint (the same for every joint).

    Attributes:
        q, qd, s: :class:`SetTable` of q_i, qd_i and |s_i|.
        rule_q, rule_qd: (R,) int, the q-set and qd-set index of every rule of f_hat_i.
            theta_if has R entries, theta_ig m_q, theta_ip m_s; z_i = [theta_f, theta_g,
            theta_p] has R + m_q + m_s entries.
    """

    q: SetTable
    qd: SetTable
    s: SetTable
    rule_q: object
    rule_qd: object


class LawScratch(NamedTuple):
    """Scratch of one joint law evaluation: grades of q, qd, |s| and the rule weights xi_f."""

    mu_q: object
    mu_qd: object
    mu_s: object
    xi_f: object


@register_jitable(forceinline=True)
def exp_capped(x):
    """exp(x), +inf beyond float64's range (no OverflowError in plain Python)."""
    if x > EXP_MAX:
        return math.inf
    return math.exp(x)


@register_jitable(forceinline=True)
def divide(a, b):
    """a / b with IEEE semantics also in plain Python (b = 0 gives +-inf or nan)."""
    if b == 0.0:
        if a == 0.0 or a != a:
            return math.nan
        return math.inf if (a > 0.0) == (math.copysign(1.0, b) > 0.0) else -math.inf
    return a / b


@register_jitable(forceinline=True)
def membership_grades(st, x, mu):
    """Grades of x into mu[0:m] (Gaussian: up to a common factor > 0, which xi cancels).

    Gaussian sets mu_l = exp(-((x - c_l) / w_l)^2 / 2). For uniform sets the grades
    relative to set l* (near x) follow from one exponential: mu_{l+1} / mu_l =
    E T_{l - l*} upwards and mu_{l-1} / mu_l = T_{l* - l} / E downwards, with
    E = exp(delta d*), d* = (x - c_l*) / w. Triangular sets max(0, 1 - |x - c_l| / w_l)
    with shoulders at both ends.
    """
    c = st.centres
    iw = st.inv_widths
    m = len(c)
    if st.kind == KIND_GAUSSIAN:
        if st.uniform != 0:
            ratios = st.ratios
            delta = st.delta
            f = (x - c[0]) * iw[0] / delta + 0.5
            ls = 0
            if f >= m - 1:
                ls = m - 1
            elif f > 1.0:
                ls = int(f)
            e = exp_capped(delta * ((x - c[ls]) * iw[0]))
            einv = divide(1.0, e)
            mu[ls] = 1.0
            g = 1.0
            for j in range(m - 1 - ls):
                g *= e * ratios[j]
                mu[ls + 1 + j] = g
            g = 1.0
            for j in range(ls):
                g *= einv * ratios[j]
                mu[ls - 1 - j] = g
        else:
            for k in range(m):
                d = (x - c[k]) * iw[k]
                mu[k] = math.exp(-0.5 * d * d)
    else:
        for k in range(m):
            v = 1.0 - abs(x - c[k]) * iw[k]
            mu[k] = v if v > 0.0 else 0.0
        if x <= c[0]:
            mu[0] = 1.0
        if x >= c[m - 1]:
            mu[m - 1] = 1.0


@register_jitable
def log_grades(st, x, mu):
    """log mu_l(x) of Gaussian sets into mu[0:m]."""
    c = st.centres
    iw = st.inv_widths
    for k in range(len(c)):
        d = (x - c[k]) * iw[k]
        mu[k] = -0.5 * d * d


@register_jitable(forceinline=True)
def normalise(w, m):
    """w[0:m] /= sum(w[0:m]) in place; False (w unchanged) if sum <= 1e-300 (underflow)."""
    tot = 0.0
    for k in range(m):
        tot += w[k]
    if tot > 1e-300:
        inv = 1.0 / tot
        for k in range(m):
            w[k] = w[k] * inv
        return True
    return False


@register_jitable
def softmax(w, m):
    """w[0:m] <- exp(w - max w) / sum(exp(w - max w)) (log-domain normalisation)."""
    top = w[0]
    for k in range(1, m):
        if w[k] > top:
            top = w[k]
    tot = 0.0
    for k in range(m):
        v = math.exp(w[k] - top)
        w[k] = v
        tot += v
    inv = 1.0 / tot
    for k in range(m):
        w[k] = w[k] * inv


@register_jitable(forceinline=True)
def weighted_sum(theta, t0, xi, m):
    """theta[t0 : t0 + m]^T xi[0:m]."""
    acc = 0.0
    for k in range(m):
        acc += theta[t0 + k] * xi[k]
    return acc


@register_jitable(forceinline=True)
def basis_1d(st, x, mu):
    """Normalised basis xi of a one-input system in mu[0:m], grades already in mu (eq. 11-12).

    If the grades all underflowed: Gaussian -> softmax of the log-grades, triangular -> 0.
    """
    m = len(st.centres)
    if normalise(mu, m):
        return
    if st.kind == KIND_GAUSSIAN:
        log_grades(st, x, mu)
        softmax(mu, m)
    else:
        for k in range(m):
            mu[k] = 0.0


@register_jitable(forceinline=True)
def basis_f(fz, q, qd, sc):
    """xi_f(q_i, qd_i) into sc.xi_f[0:R], grades of q and qd in sc.mu_q / sc.mu_qd (eq. 10).

    On return sc.mu_q holds the (unnormalised) grades of q again (xi_g starts from them).
    """
    rq, rqd = fz.rule_q, fz.rule_qd
    xi, mu_q, mu_qd = sc.xi_f, sc.mu_q, sc.mu_qd
    nr = len(rq)
    for r in range(nr):
        xi[r] = mu_q[rq[r]] * mu_qd[rqd[r]]
    if normalise(xi, nr):
        return
    if fz.q.kind == KIND_GAUSSIAN:
        log_grades(fz.q, q, mu_q)
        log_grades(fz.qd, qd, mu_qd)
        for r in range(nr):
            xi[r] = mu_q[rq[r]] + mu_qd[rqd[r]]
        softmax(xi, nr)
        membership_grades(fz.q, q, mu_q)
    else:
        for r in range(nr):
            xi[r] = 0.0
