"""numba kernels of the fast closed loop: the decentralized controller (eq. 10-14, 26-29).

Everything a kernel needs is packed by :mod:`modarm.fast.layout` into two flat
arrays, so that one call from Python passes few arguments (the numba dispatcher
costs about 50 ns per array argument):

* ``ipar`` (int64): sizes, membership kinds, option flags, the rule base and the
  offsets of theta_f, theta_g, theta_p of every joint inside z;
* ``fpar`` (float64): per joint a block of gains, P_i entries and membership
  centres / inverse widths.

Per joint i (local measurements only: q_i, qd_i and the joint's own reference)::

    e_i   = [q_i - y_ir, qd_i - yd_ir]
    s_i   = e_i^T P_i B_i = P_i[0, 1] e_i0 + P_i[1, 1] e_i1
    f_hat = theta_f^T xi_f(q_i, qd_i)                                   (10)
    g_hat = theta_g^T xi_g(q_i)                                         (11)
    p_hat = theta_p^T xi_p(|s_i|)                                       (12)
    u_ia  = -s_i / r_i                                                  (26)
    u_i   = [-sgn(s_i) p_hat - f_hat - K_i^T e_i + ydd_ir + u_ia] / g_hat   (14)
    theta_f' = eta_f s_i xi_f                                           (27)
    theta_g' = eta_g s_i xi_g u_i                                       (28)
    theta_p' = eta_p |s_i| xi_p                                         (29)

with sgn(0) = 0. The torque handed to the plant adds joint friction,
tau_i = u_i - damping_i qd_i - coulomb_i sgn(qd_i). The normalised basis
vectors xi are computed as in :mod:`modarm.fuzzy`: Gaussian grades through
their logarithms, shifted by the largest one before exponentiation.

All kernels are compiled with ``cache=True`` and without fastmath, so they follow
IEEE arithmetic like the numpy reference.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# --- ipar header ------------------------------------------------------------------------------
I_N = 0  # number of joints n
I_MQ = 1  # sets on q
I_MQD = 2  # sets on qd
I_MS = 3  # sets on |s|
I_R = 4  # rules of f_hat
I_NJ = 5  # float block size per joint in fpar
I_KQ = 6  # membership kind of q and qd (0 Gaussian, 1 triangular)
I_KS = 8  # membership kind of |s|
I_FLAGS = 9  # option bits, see FLAG_*
I_NZ = 10  # number of adaptive parameters
I_NS = 11  # closed-loop state size 2n + nz
HEADER = 16  # rule_a (R), rule_b (R), off_f (n), off_g (n), off_p (n) follow

KIND_GAUSSIAN = 0
KIND_TRIANGULAR = 1

FLAG_G_PROJECTION = 1  # g_hat >= g_min (dead zone and sigma are on when their value is > 0)

# --- fpar per-joint block ---------------------------------------------------------------------
F_K1 = 0
F_K2 = 1
F_P12 = 2
F_P22 = 3
F_R = 4
F_ETA_F = 5
F_ETA_G = 6
F_ETA_P = 7
F_G_MIN = 8
F_DEAD_ZONE = 9
F_SIGMA = 10
F_DAMPING = 11
F_COULOMB = 12
F_SETS = 16  # then one block per input (q, qd, |s|), see set_block_size


def set_block_size(m: int) -> int:
    """fpar entries of one input with m sets: c (m), 1/w (m), T (m), c0, 1/w0, delta, uniform."""
    return 3 * m + 4


@njit(cache=True, inline="always")
def _sgn(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _grades(x, kind, F, fr, o, m, W, w0):
    """Membership grades of x into W[8, w0 : w0 + m] (Gaussian: up to a common factor > 0).

    Gaussian sets mu_l = exp(-((x - c_l) / w_l)^2 / 2). For evenly spaced centres with
    equal widths (``uniform``), the grades relative to the nearest set l* follow from
    one exponential: g_{l+1} / g_l = E T_{l - l*} upwards and g_{l-1} / g_l = T_{l* - l} / E
    downwards, with E = exp(delta d*), d* = (x - c_l*) / w, T_j = exp(-delta^2 / 2 - j delta^2).
    The common factor cancels in the normalised basis. Otherwise one exp per set.
    Triangular sets are exact, with shoulders at both ends.

    (Kernels index 2-D arrays with row numbers instead of taking views: every array
    view costs numba two atomic reference-count updates.)
    """
    if kind == KIND_GAUSSIAN:
        c0 = o + 3 * m
        if F[fr, c0 + 3] != 0.0:
            iw = F[fr, c0 + 1]
            delta = F[fr, c0 + 2]
            f = (x - F[fr, c0]) * iw / delta + 0.5
            ls = 0
            if f >= m - 1:
                ls = m - 1
            elif f > 1.0:
                ls = int(f)
            ds = (x - F[fr, o + ls]) * iw
            e = math.exp(delta * ds)
            einv = 1.0 / e
            W[8, w0 + ls] = 1.0
            g = 1.0
            for j in range(m - 1 - ls):
                g *= e * F[fr, o + 2 * m + j]
                W[8, w0 + ls + 1 + j] = g
            g = 1.0
            for j in range(ls):
                g *= einv * F[fr, o + 2 * m + j]
                W[8, w0 + ls - 1 - j] = g
        else:
            for k in range(m):
                d = (x - F[fr, o + k]) * F[fr, o + m + k]
                W[8, w0 + k] = math.exp(-0.5 * d * d)
    else:
        for k in range(m):
            v = 1.0 - abs(x - F[fr, o + k]) * F[fr, o + m + k]
            W[8, w0 + k] = v if v > 0.0 else 0.0
        if x <= F[fr, o]:
            W[8, w0] = 1.0
        if x >= F[fr, o + m - 1]:
            W[8, w0 + m - 1] = 1.0


@njit(cache=True, inline="always", error_model="numpy")
def _log_grades(x, F, fr, o, m, W, w0):
    for k in range(m):
        d = (x - F[fr, o + k]) * F[fr, o + m + k]
        W[8, w0 + k] = -0.5 * d * d


@njit(cache=True, inline="always", error_model="numpy")
def _normalise_dot(W, w0, m, yr, t0):
    """xi = w / sum(w) in place and theta^T xi with theta = W[yr, t0:t0+m] (eq. 10-12).

    Returns (fired, theta^T xi); fired is False (and nothing is changed) if sum(w) <= 1e-300.
    """
    tot = 0.0
    for k in range(m):
        tot += W[8, w0 + k]
    if tot > 1e-300:
        inv = 1.0 / tot
        acc = 0.0
        for k in range(m):
            v = W[8, w0 + k] * inv
            W[8, w0 + k] = v
            acc += W[yr, t0 + k] * v
        return True, acc
    return False, 0.0


@njit(cache=True, inline="always", error_model="numpy")
def _softmax(W, w0, m):
    top = W[8, w0]
    for k in range(1, m):
        if W[8, w0 + k] > top:
            top = W[8, w0 + k]
    tot = 0.0
    for k in range(m):
        v = math.exp(W[8, w0 + k] - top)
        W[8, w0 + k] = v
        tot += v
    inv = 1.0 / tot
    for k in range(m):
        W[8, w0 + k] = W[8, w0 + k] * inv


@njit(cache=True, inline="always")
def _dot(W, yr, t0, w0, m):
    acc = 0.0
    for k in range(m):
        acc += W[yr, t0 + k] * W[8, w0 + k]
    return acc


@njit(cache=True, inline="always", error_model="numpy")
def _output_1d(x, kind, F, fr, o, m, W, w0, yr, t0):
    """theta^T xi of a one-input fuzzy system whose grades are in W[8, w0:w0+m] (eq. 11, 12).

    Normalises the grades in place; if they all underflowed, recomputes them in the log
    domain (Gaussian sets: a softmax of the log-grades) or sets xi = 0 (other shapes).
    """
    ok, out = _normalise_dot(W, w0, m, yr, t0)
    if ok:
        return out
    if kind == KIND_GAUSSIAN:
        _log_grades(x, F, fr, o, m, W, w0)
        _softmax(W, w0, m)
    else:
        for k in range(m):
            W[8, w0 + k] = 0.0
    return _dot(W, yr, t0, w0, m)


@njit(cache=True, error_model="numpy")
def control(W, yr, dr, R, rr, F, fr, ipar):
    """Decentralized controller of all joints at closed-loop state y (eq. 10-14, 26-29).

    Same semantics as :meth:`modarm.control.joint.JointController.evaluate`, joint by
    joint: sgn(0) = 0, xi normalised as in :class:`modarm.fuzzy.FuzzyBasis` (log-domain
    softmax if the Gaussian products underflow, zeros if no triangular rule fires),
    the named deviations (g_hat projection, dead zone, sigma) as in
    :class:`modarm.control.params.RobustModification`.

    Args:
        W: work array; reads y = W[yr] = [q (n), qd (n), z (nz)]; writes
            W[dr, :n] = qd, W[dr, 2n:] = z' (27)-(29) (W[dr, n:2n] is left to the
            plant), W[6, :n] = tau = u - (damping qd + coulomb sgn(qd)) [N.m],
            W[7, :n] = u (14) [N.m]; W[8] is scratch (>= m_q + m_qd + m_s + R).
        R, rr: reference row R[rr] = [y_r (n), yd_r (n), ydd_r (n)] [rad, rad/s, rad/s^2].
        F, fr: float parameters F[fr] (:mod:`modarm.fast.layout`). ipar: int layout.
    """
    n = ipar[I_N]
    mq = ipar[I_MQ]
    mqd = ipar[I_MQD]
    ms = ipar[I_MS]
    nr = ipar[I_R]
    nj = ipar[I_NJ]
    kq = ipar[I_KQ]
    ks = ipar[I_KS]
    proj = ipar[I_FLAGS] & FLAG_G_PROJECTION
    ra = HEADER
    rb = HEADER + nr
    of = HEADER + 2 * nr
    og = of + n
    op = og + n
    wq = 0
    wqd = mq
    ws = mq + mqd
    wf = mq + mqd + ms
    z0 = 2 * n
    bq = 3 * mq + 4  # set_block_size
    bqd = 3 * mqd + 4
    for i in range(n):
        b = i * nj
        q = W[yr, i]
        qd = W[yr, n + i]
        e0 = q - R[rr, i]
        e1 = qd - R[rr, n + i]
        s = F[fr, b + F_P12] * e0 + F[fr, b + F_P22] * e1
        abs_s = abs(s)
        o_q = b + F_SETS
        o_qd = o_q + bq
        o_s = o_qd + bqd
        _grades(q, kq, F, fr, o_q, mq, W, wq)
        _grades(qd, kq, F, fr, o_qd, mqd, W, wqd)
        _grades(abs_s, ks, F, fr, o_s, ms, W, ws)
        # xi_f: product inference over the rule base (10)
        for r in range(nr):
            W[8, wf + r] = W[8, wq + ipar[ra + r]] * W[8, wqd + ipar[rb + r]]
        tf = z0 + ipar[of + i]
        tg = z0 + ipar[og + i]
        tp = z0 + ipar[op + i]
        ok, f_hat = _normalise_dot(W, wf, nr, yr, tf)  # (10)
        if not ok:
            if kq == KIND_GAUSSIAN:
                _log_grades(q, F, fr, o_q, mq, W, wq)
                _log_grades(qd, F, fr, o_qd, mqd, W, wqd)
                for r in range(nr):
                    W[8, wf + r] = W[8, wq + ipar[ra + r]] + W[8, wqd + ipar[rb + r]]
                _softmax(W, wf, nr)
                _grades(q, kq, F, fr, o_q, mq, W, wq)
            else:
                for r in range(nr):
                    W[8, wf + r] = 0.0
            f_hat = _dot(W, yr, tf, wf, nr)
        g_hat = _output_1d(q, kq, F, fr, o_q, mq, W, wq, yr, tg)  # (11)
        p_hat = _output_1d(abs_s, ks, F, fr, o_s, ms, W, ws, yr, tp)  # (12)
        u_a = -s / F[fr, b + F_R]  # (26)
        g_min = F[fr, b + F_G_MIN]
        g_div = g_hat if not proj or g_hat >= g_min else g_min
        ui = (
            -_sgn(s) * p_hat
            - f_hat
            - (F[fr, b + F_K1] * e0 + F[fr, b + F_K2] * e1)
            + R[rr, 2 * n + i]
            + u_a
        ) / g_div  # (14)
        W[7, i] = ui
        W[6, i] = ui - (F[fr, b + F_DAMPING] * qd + F[fr, b + F_COULOMB] * _sgn(qd))
        W[dr, i] = qd
        cf = F[fr, b + F_ETA_F] * s
        for r in range(nr):
            W[dr, tf + r] = cf * W[8, wf + r]  # (27)
        cg = F[fr, b + F_ETA_G] * s * ui
        for k in range(mq):
            W[dr, tg + k] = cg * W[8, wq + k]  # (28)
        if proj and g_hat <= g_min:
            rate = 0.0
            nrm = 0.0
            for k in range(mq):
                rate += W[8, wq + k] * W[dr, tg + k]
                nrm += W[8, wq + k] * W[8, wq + k]
            if rate < 0.0:  # projection keeping g_hat >= g_min
                kk = rate / nrm
                for k in range(mq):
                    W[dr, tg + k] = W[dr, tg + k] - kk * W[8, wq + k]
        eta_p = F[fr, b + F_ETA_P]
        cp = eta_p * abs_s if abs_s > F[fr, b + F_DEAD_ZONE] else 0.0
        sigma = F[fr, b + F_SIGMA]
        if sigma > 0.0:  # (29) with sigma-modification
            cs = eta_p * sigma
            for k in range(ms):
                W[dr, tp + k] = cp * W[8, ws + k] - cs * W[yr, tp + k]
        else:
            for k in range(ms):
                W[dr, tp + k] = cp * W[8, ws + k]  # (29)


# --- single run: one RK4 step = 4 x (kernel, ABA) ----------------------------------------------
# Work array W (9, width): 0 x, 1 stage state y, 2..5 k1..k4, 6 tau, 7 u, 8 scratch.
# Reference rows per chunk: 3 kk -> t_k = k h, 3 kk + 1 -> t_k + h/2, 3 kk + 2 -> t_k + h.
# F is (1, NF) for a single run.

ST_OK = 0
ST_NONFINITE = 1
ST_ERROR = 2
ST_VELOCITY = 3
CODE = 1 << 20  # status = kind * CODE + index


@njit(cache=True)
def start(W, F, ipar, R):
    """Stage 1 of the first step: y = x, controller at R[0] into k1 (row 2)."""
    ns = ipar[I_NS]
    for k in range(ns):
        W[1, k] = W[0, k]
    control(W, 1, 2, R, 0, F, 0, ipar)


@njit(cache=True, inline="always")
def stage_state(j, kk, h, W, F, fr, ipar, R):
    """Given k_{j+1} complete in W[2 + j] (j = 0..2), form y = x + c k_{j+1} and run the
    controller for k_{j+2} (c = h/2, h/2, h; reference rows 3 kk + 1, 3 kk + 1, 3 kk + 2)."""
    ns = ipar[I_NS]
    row = 2 + j
    c = 0.5 * h if j < 2 else h
    for k in range(ns):
        W[1, k] = W[0, k] + c * W[row, k]
    control(W, 1, row + 1, R, 3 * kk + (1 if j < 2 else 2), F, fr, ipar)


@njit(cache=True)
def stage(j, kk, h, a, W, F, ipar, R):
    """Finish RK4 stage j (0..2) with plant acceleration a and prepare stage j + 1.

    Stage states (classic RK4): y2 = x + h/2 k1, y3 = x + h/2 k2, y4 = x + h k3 at
    reference rows 3 kk + 1 (t + h/2) and 3 kk + 2 (t + h).
    """
    n = ipar[I_N]
    for k in range(n):
        W[2 + j, n + k] = a[k]
    stage_state(j, kk, h, W, F, 0, ipar, R)


@njit(cache=True, inline="always")
def combine(W, h, ns):
    """x += h/6 (k1 + 2 k2 + 2 k3 + k4) (rows 2..5 of W), y = x."""
    h6 = h / 6.0
    for k in range(ns):
        x = W[0, k] + (W[2, k] + 2.0 * W[3, k] + 2.0 * W[4, k] + W[5, k]) * h6
        W[0, k] = x
        W[1, k] = x


@njit(cache=True, inline="always")
def finish_state(kk, k_next, h, W, F, ipar, R, rec, zrec, lim):
    """With k4 in W[5]: combine, check, controller for k1 of step k_next, record."""
    n = ipar[I_N]
    ns = ipar[I_NS]
    combine(W, h, ns)
    for k in range(ns):
        if not math.isfinite(W[0, k]):
            return ST_NONFINITE * CODE + k
    rr = 3 * kk + 3
    every = int(lim[2])
    if k_next % every == 0:
        for k in range(n):
            if abs(W[0, k] - R[rr, k]) > lim[0]:
                return ST_ERROR * CODE + k
        for k in range(n):
            if abs(W[0, n + k]) > lim[1]:
                return ST_VELOCITY * CODE + k
    control(W, 1, 2, R, rr, F, 0, ipar)
    re = int(lim[3])
    if k_next % re == 0:
        i = k_next // re
        for k in range(2 * n):
            rec[i, k] = W[0, k]
        for k in range(n):
            rec[i, 2 * n + k] = W[7, k]
    ze = int(lim[4])
    if k_next % ze == 0:
        i = k_next // ze
        for k in range(ns - 2 * n):
            zrec[i, k] = W[0, 2 * n + k]
    return 0


@njit(cache=True)
def finish(kk, k_next, h, a, W, F, ipar, R, rec, zrec, lim):
    """Finish stage 4, x += h/6 (k1 + 2 k2 + 2 k3 + k4), then stage 1 of step k_next.

    The divergence rules of :func:`modarm.sim.reference.run_reference_loop`: a
    non-finite state, then (every ``lim[2]`` steps) |q_i - y_ir| > lim[0] or
    |qd_i| > lim[1]. Without divergence, records [q, qd, tau] into rec[k_next // lim[3]]
    when k_next % lim[3] == 0 and z into zrec[k_next // lim[4]] when k_next % lim[4] == 0.

    Returns:
        0, or kind * CODE + index (kind ST_NONFINITE: first non-finite entry of x;
        ST_ERROR / ST_VELOCITY: the offending joint).
    """
    n = ipar[I_N]
    for k in range(n):
        W[5, n + k] = a[k]
    return finish_state(kk, k_next, h, W, F, ipar, R, rec, zrec, lim)


# --- batched: B runs in lockstep ---------------------------------------------------------------
# WB (B, 9, width): one single-run work array per run. Q/V/T/A (B, n) C-ordered plant inputs
# and output (their transposes are the Fortran (n, B) buffers of abaInParallel). F is
# (P, NF) with P = 1 (shared) or B; R is (Rb, G, 3n), Rb = 1 or B.


@njit(cache=True, parallel=True)
def batch_stage(j, h, rr, A, WB, R, F, ipar, Q, V, T, U):
    """One RK4 stage transition for all runs, the arithmetic of :func:`stage` / :func:`finish`.

    j = -1: start (y = x); j = 0..2: store A into k_{j+1}, y = x + c k_{j+1}
    (c = h/2, h/2, h); j = 3: store A into k4, x += h/6 (k1 + 2 k2 + 2 k3 + k4), y = x.
    Then the controller at y and reference row rr writes the next k (k1 after j = -1 or 3),
    U = u, and the plant inputs Q = q, V = qd, T = tau of every run.
    """
    nb = WB.shape[0]
    n = ipar[I_N]
    ns = ipar[I_NS]
    shared_p = F.shape[0] == 1
    shared_r = R.shape[0] == 1
    c = 0.5 * h if j < 2 else h
    for bb in prange(nb):
        b = np.int64(bb)
        fr = np.int64(0) if shared_p else b
        W = WB[b]
        if j == -1:
            for k in range(ns):
                W[1, k] = W[0, k]
            nxt = 2
        elif j < 3:
            row = 2 + j
            for k in range(n):
                W[row, n + k] = A[b, k]
            for k in range(ns):
                W[1, k] = W[0, k] + c * W[row, k]
            nxt = row + 1
        else:
            for k in range(n):
                W[5, n + k] = A[b, k]
            combine(W, h, ns)
            nxt = 2
        control(W, 1, nxt, R[0] if shared_r else R[b], rr, F, fr, ipar)
        for k in range(n):
            Q[b, k] = W[1, k]
            V[b, k] = W[1, n + k]
            T[b, k] = W[6, k]
            U[b, k] = W[7, k]


@njit(cache=True)
def batch_first_bad(WB, ns):
    """(run, entry) of the first non-finite state entry, or (-1, -1)."""
    for b in range(WB.shape[0]):
        for k in range(ns):
            if not math.isfinite(WB[b, 0, k]):
                return b, k
    return -1, -1


def scratch_width(ipar: np.ndarray) -> int:
    """Length of the scratch buffer the controller needs."""
    return int(ipar[I_MQ] + ipar[I_MQD] + ipar[I_MS] + ipar[I_R])
