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
def _grades(x, kind, fpar, o, m, out):
    """Membership grades of x into out[:m] (Gaussian: up to a common positive factor).

    Gaussian sets mu_l = exp(-((x - c_l) / w_l)^2 / 2). For evenly spaced centres with
    equal widths (``uniform``), the grades relative to the nearest set l* follow from
    one exponential: g_{l+1} / g_l = E T_{l - l*} upwards and g_{l-1} / g_l = T_{l* - l} / E
    downwards, with E = exp(delta d*), d* = (x - c_l*) / w, T_j = exp(-delta^2 / 2 - j delta^2).
    A common factor cancels in the normalised basis. Otherwise one exp per set.
    Triangular sets are exact, with shoulders at both ends.
    """
    if kind == KIND_GAUSSIAN:
        c0 = o + 3 * m
        if fpar[c0 + 3] != 0.0:
            iw = fpar[c0 + 1]
            delta = fpar[c0 + 2]
            d0 = (x - fpar[c0]) * iw
            f = d0 / delta + 0.5
            ls = 0
            if f >= m - 1:
                ls = m - 1
            elif f > 1.0:
                ls = int(f)
            ds = (x - fpar[o + ls]) * iw
            e = math.exp(delta * ds)
            einv = 1.0 / e
            out[ls] = 1.0
            g = 1.0
            for j in range(m - 1 - ls):
                g *= e * fpar[o + 2 * m + j]
                out[ls + 1 + j] = g
            g = 1.0
            for j in range(ls):
                g *= einv * fpar[o + 2 * m + j]
                out[ls - 1 - j] = g
        else:
            for k in range(m):
                d = (x - fpar[o + k]) * fpar[o + m + k]
                out[k] = math.exp(-0.5 * d * d)
    else:
        for k in range(m):
            v = 1.0 - abs(x - fpar[o + k]) * fpar[o + m + k]
            out[k] = v if v > 0.0 else 0.0
        if x <= fpar[o]:
            out[0] = 1.0
        if x >= fpar[o + m - 1]:
            out[m - 1] = 1.0


@njit(cache=True, inline="always", error_model="numpy")
def _log_grades(x, fpar, o, m, out):
    for k in range(m):
        d = (x - fpar[o + k]) * fpar[o + m + k]
        out[k] = -0.5 * d * d


@njit(cache=True, inline="always", error_model="numpy")
def _normalise(w, m):
    """xi = w / sum(w) in place (eq. 10-12); returns False if nothing fired (sum <= 1e-300)."""
    tot = 0.0
    for k in range(m):
        tot += w[k]
    if tot > 1e-300:
        inv = 1.0 / tot
        for k in range(m):
            w[k] = w[k] * inv
        return True
    return False


@njit(cache=True, inline="always", error_model="numpy")
def _softmax(w, m):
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


@njit(cache=True, inline="always")
def _dot(theta, t0, xi, m):
    acc = 0.0
    for k in range(m):
        acc += theta[t0 + k] * xi[k]
    return acc


@njit(cache=True, error_model="numpy")
def control(y, ref, fpar, ipar, sc, tau, u, dy):
    """Decentralized controller of all joints at closed-loop state y (eq. 10-14, 26-29).

    Same semantics as :meth:`modarm.control.joint.JointController.evaluate`, joint by
    joint: sgn(0) = 0, xi normalised as in :class:`modarm.fuzzy.FuzzyBasis` (log-domain
    softmax if the Gaussian products underflow, zeros if no triangular rule fires),
    the named deviations (g_hat projection, dead zone, sigma) as in
    :class:`modarm.control.params.RobustModification`.

    Args:
        y: closed-loop state [q (n), qd (n), z (nz)].
        ref: reference at the same time [y_r (n), yd_r (n), ydd_r (n)] [rad, rad/s, rad/s^2].
        fpar, ipar: packed parameters (:mod:`modarm.fast.layout`).
        sc: scratch, length >= m_q + m_qd + m_s + R.
        tau: out, plant torque u - (damping qd + coulomb sgn(qd)), shape (n,) [N.m].
        u: out, controller torque (14), shape (n,) [N.m].
        dy: out, dy[:n] = qd and dy[2n:] = z' (27)-(29); dy[n:2n] is left to the plant.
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
    xq = sc[0:mq]
    xqd = sc[mq : mq + mqd]
    xs = sc[mq + mqd : mq + mqd + ms]
    xf = sc[mq + mqd + ms : mq + mqd + ms + nr]
    z0 = 2 * n
    bq = 3 * mq + 4  # set_block_size
    bqd = 3 * mqd + 4
    for i in range(n):
        b = i * nj
        q = y[i]
        qd = y[n + i]
        e0 = q - ref[i]
        e1 = qd - ref[n + i]
        s = fpar[b + F_P12] * e0 + fpar[b + F_P22] * e1
        abs_s = abs(s)
        o_q = b + F_SETS
        o_qd = o_q + bq
        o_s = o_qd + bqd
        _grades(q, kq, fpar, o_q, mq, xq)
        _grades(qd, kq, fpar, o_qd, mqd, xqd)
        _grades(abs_s, ks, fpar, o_s, ms, xs)
        # xi_f: product inference over the rule base (10)
        for r in range(nr):
            xf[r] = xq[ipar[ra + r]] * xqd[ipar[rb + r]]
        if not _normalise(xf, nr):
            if kq == KIND_GAUSSIAN:
                _log_grades(q, fpar, o_q, mq, xq)
                _log_grades(qd, fpar, o_qd, mqd, xqd)
                for r in range(nr):
                    xf[r] = xq[ipar[ra + r]] + xqd[ipar[rb + r]]
                _softmax(xf, nr)
                _grades(q, kq, fpar, o_q, mq, xq)
            else:
                for r in range(nr):
                    xf[r] = 0.0
        if not _normalise(xq, mq):
            if kq == KIND_GAUSSIAN:
                _log_grades(q, fpar, o_q, mq, xq)
                _softmax(xq, mq)
            else:
                for k in range(mq):
                    xq[k] = 0.0
        if not _normalise(xs, ms):
            if ks == KIND_GAUSSIAN:
                _log_grades(abs_s, fpar, o_s, ms, xs)
                _softmax(xs, ms)
            else:
                for k in range(ms):
                    xs[k] = 0.0
        tf = z0 + ipar[of + i]
        tg = z0 + ipar[og + i]
        tp = z0 + ipar[op + i]
        f_hat = _dot(y, tf, xf, nr)  # (10)
        g_hat = _dot(y, tg, xq, mq)  # (11)
        p_hat = _dot(y, tp, xs, ms)  # (12)
        u_a = -s / fpar[b + F_R]  # (26)
        g_min = fpar[b + F_G_MIN]
        g_div = g_hat if not proj or g_hat >= g_min else g_min
        ui = (
            -_sgn(s) * p_hat
            - f_hat
            - (fpar[b + F_K1] * e0 + fpar[b + F_K2] * e1)
            + ref[2 * n + i]
            + u_a
        ) / g_div  # (14)
        u[i] = ui
        tau[i] = ui - (fpar[b + F_DAMPING] * qd + fpar[b + F_COULOMB] * _sgn(qd))
        dy[i] = qd
        cf = fpar[b + F_ETA_F] * s
        for r in range(nr):
            dy[tf + r] = cf * xf[r]  # (27)
        cg = fpar[b + F_ETA_G] * s * ui
        for k in range(mq):
            dy[tg + k] = cg * xq[k]  # (28)
        if proj and g_hat <= g_min:
            rate = 0.0
            nrm = 0.0
            for k in range(mq):
                rate += xq[k] * dy[tg + k]
                nrm += xq[k] * xq[k]
            if rate < 0.0:  # projection keeping g_hat >= g_min
                kk = rate / nrm
                for k in range(mq):
                    dy[tg + k] = dy[tg + k] - kk * xq[k]
        eta_p = fpar[b + F_ETA_P]
        cp = eta_p * abs_s if abs_s > fpar[b + F_DEAD_ZONE] else 0.0
        sigma = fpar[b + F_SIGMA]
        if sigma > 0.0:  # (29) with sigma-modification
            cs = eta_p * sigma
            for k in range(ms):
                dy[tp + k] = cp * xs[k] - cs * y[tp + k]
        else:
            for k in range(ms):
                dy[tp + k] = cp * xs[k]  # (29)


# --- single run: one RK4 step = 4 x (kernel, ABA) ----------------------------------------------
# Work array W (9, width): 0 x, 1 stage state y, 2..5 k1..k4, 6 tau, 7 u, 8 scratch.
# Reference rows per chunk: 3 kk -> t_k = k h, 3 kk + 1 -> t_k + h/2, 3 kk + 2 -> t_k + h.

ST_OK = 0
ST_NONFINITE = 1
ST_ERROR = 2
ST_VELOCITY = 3
CODE = 1 << 20  # status = kind * CODE + index


@njit(cache=True)
def start(W, fpar, ipar, ref):
    """Stage 1 of the first step: y = x, controller at ref[0]."""
    ns = ipar[I_NS]
    for k in range(ns):
        W[1, k] = W[0, k]
    control(W[1], ref[0], fpar, ipar, W[8], W[6], W[7], W[2])


@njit(cache=True)
def stage(j, kk, h, a, W, fpar, ipar, ref):
    """Finish RK4 stage j (0..2) with plant acceleration a and prepare stage j + 1.

    Stage states (classic RK4): y2 = x + h/2 k1, y3 = x + h/2 k2, y4 = x + h k3 at
    reference rows 3 kk + 1 (t + h/2) and 3 kk + 2 (t + h).
    """
    n = ipar[I_N]
    ns = ipar[I_NS]
    row = 2 + j
    for k in range(n):
        W[row, n + k] = a[k]
    c = 0.5 * h if j < 2 else h
    for k in range(ns):
        W[1, k] = W[0, k] + c * W[row, k]
    r = 3 * kk + (1 if j < 2 else 2)
    control(W[1], ref[r], fpar, ipar, W[8], W[6], W[7], W[row + 1])


@njit(cache=True)
def finish(kk, k_next, h, a, W, fpar, ipar, ref, rec, zrec, lim):
    """Finish stage 4, x += h/6 (k1 + 2 k2 + 2 k3 + k4), then stage 1 of step k_next.

    The divergence rules of :func:`modarm.sim.reference.run_reference_loop`: a
    non-finite state, then (every ``lim[2]`` steps) |q_i - y_ir| > lim[0] or
    |qd_i| > lim[1]. Without divergence, records [q, qd, tau] into rec[k_next // lim[3]]
    when k_next % lim[3] == 0 and z into zrec[k_next // lim[4]] when k_next % lim[4] == 0
    (rec and zrec are views whose row 0 is the chunk's first record).

    Returns:
        0, or kind * CODE + index (kind ST_NONFINITE: first non-finite entry of x;
        ST_ERROR / ST_VELOCITY: the offending joint).
    """
    n = ipar[I_N]
    ns = ipar[I_NS]
    for k in range(n):
        W[5, n + k] = a[k]
    h6 = h / 6.0
    for k in range(ns):
        x = W[0, k] + (W[2, k] + 2.0 * W[3, k] + 2.0 * W[4, k] + W[5, k]) * h6
        W[0, k] = x
        W[1, k] = x
    for k in range(ns):
        if not math.isfinite(W[0, k]):
            return ST_NONFINITE * CODE + k
    r = ref[3 * kk + 3]
    every = int(lim[2])
    if k_next % every == 0:
        for k in range(n):
            if abs(W[0, k] - r[k]) > lim[0]:
                return ST_ERROR * CODE + k
        for k in range(n):
            if abs(W[0, n + k]) > lim[1]:
                return ST_VELOCITY * CODE + k
    control(W[1], r, fpar, ipar, W[8], W[6], W[7], W[2])
    re = int(lim[3])
    if k_next % re == 0:
        o = rec[k_next // re]
        for k in range(2 * n):
            o[k] = W[0, k]
        for k in range(n):
            o[2 * n + k] = W[7, k]
    ze = int(lim[4])
    if k_next % ze == 0:
        o = zrec[k_next // ze]
        for k in range(ns - 2 * n):
            o[k] = W[0, 2 * n + k]
    return 0


# --- batched: B runs in lockstep ---------------------------------------------------------------
# X (B, ns) state, Y (B, ns) stage state, K (4, B, ns), Q/V/T (B, n) C-ordered stage inputs of
# the plant (their transposes are the Fortran (n, B) buffers of abaInParallel), U (B, n),
# SC (B, width) scratch. fpar is (P, NF) with P = 1 (shared) or B; ref is (Rb, G, 3n), Rb = 1 or B.


@njit(cache=True, parallel=True)
def batch_stage(j, h, r, A, X, Y, K, ref, fpar, ipar, SC, Q, V, T, U):
    """One RK4 stage transition for all runs (same stage logic as :func:`stage` / :func:`finish`).

    j = -1: start (Y = X); j = 0..2: store A into K[j], Y = X + c K[j] (c = h/2, h/2, h);
    j = 3: store A into K[3], X += h/6 (K0 + 2 K1 + 2 K2 + K3), Y = X. Then the controller at
    Y and reference row r writes K[j + 1] (K[0] for j = -1 or 3), U, and the plant inputs
    Q = Y[:, :n], V = Y[:, n:2n], T = tau.
    """
    nb, ns = X.shape
    n = ipar[I_N]
    shared_p = fpar.shape[0] == 1
    shared_r = ref.shape[0] == 1
    h6 = h / 6.0
    c = 0.5 * h if j < 2 else h
    nxt = j + 1 if 0 <= j < 3 else 0
    for b in prange(nb):
        y = Y[b]
        x = X[b]
        if j == -1:
            for k in range(ns):
                y[k] = x[k]
        elif j < 3:
            kj = K[j, b]
            for k in range(n):
                kj[n + k] = A[b, k]
            for k in range(ns):
                y[k] = x[k] + c * kj[k]
        else:
            for k in range(n):
                K[3, b, n + k] = A[b, k]
            for k in range(ns):
                xv = x[k] + (K[0, b, k] + 2.0 * K[1, b, k] + 2.0 * K[2, b, k] + K[3, b, k]) * h6
                x[k] = xv
                y[k] = xv
        fp = fpar[0] if shared_p else fpar[b]
        rr = ref[0, r] if shared_r else ref[b, r]
        control(y, rr, fp, ipar, SC[b], T[b], U[b], K[nxt, b])
        for k in range(n):
            Q[b, k] = y[k]
            V[b, k] = y[n + k]


@njit(cache=True)
def batch_first_bad(X, T):
    """Index (run, entry) of the first non-finite state or torque, or (-1, -1)."""
    nb, ns = X.shape
    n = T.shape[1]
    for b in range(nb):
        for k in range(ns):
            if not math.isfinite(X[b, k]):
                return b, k
        for k in range(n):
            if not math.isfinite(T[b, k]):
                return b, ns + k
    return -1, -1


def scratch_width(ipar: np.ndarray) -> int:
    """Length of the scratch buffer the controller needs."""
    return int(ipar[I_MQ] + ipar[I_MQD] + ipar[I_MS] + ipar[I_R])
