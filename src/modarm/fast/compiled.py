"""The closed loop with the compiled plant: whole chunks of RK4 steps in one numba call.

Same RK4 stages, controller, recording and divergence rules as the per-stage loop of
:mod:`modarm.fast.loop`, with ``pinocchio.aba`` replaced by the compiled ABA of
:mod:`modarm.fast.aba` (equal to rounding). Python only samples the reference for
each chunk of steps, so the cost per step is the controller and the plant alone.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from modarm.fast import kernels as K
from modarm.fast.aba import aba_rows


@njit(cache=True)
def run_chunk(m, k0, h, W, F, ipar, R, rec, zrec, lim, parent, kind, fm, gravity, wk, acc):
    """RK4 steps k0 .. k0 + m - 1 (W holds x, and k1 / tau of step k0 from the controller).

    Returns:
        (steps completed, status): status 0, or the code of :func:`modarm.fast.kernels.finish`
        for the step k0 + steps completed.
    """
    for kk in range(m):
        for j in range(3):
            aba_rows(parent, kind, fm, gravity, W, 1, 6, 2 + j, wk, acc)
            K.stage_state(j, kk, h, W, F, 0, ipar, R)
        aba_rows(parent, kind, fm, gravity, W, 1, 6, 5, wk, acc)
        st = K.finish_state(kk, k0 + kk + 1, h, W, F, ipar, R, rec, zrec, lim)
        if st != 0:
            return kk + 1, st
    return m, 0


@njit(cache=True, parallel=True)
def run_batch_chunk(
    m, k0, h, WB, F, ipar, R, XS, US, every, parent, kind, fm, gravity, WK, ACC, status
):
    """RK4 steps k0 .. k0 + m - 1 of B independent runs, each whole chunk on one thread.

    WB (B, 9, width) holds each run's work array (x, and k1 / tau of step k0); F is
    (1 or B, NF), R (1 or B, 3 m + 1, 3n). Saves x into XS[b, k // every] and u into
    US[b, k // every] when k % every == 0. A run whose state turns non-finite stops
    and gets status[b] = the step number; the others continue.
    """
    nb = WB.shape[0]
    n = ipar[K.I_N]
    ns = ipar[K.I_NS]
    shared_p = F.shape[0] == 1
    shared_r = R.shape[0] == 1
    for bb in prange(nb):
        b = np.int64(bb)
        if status[b] != 0:
            continue
        fr = np.int64(0) if shared_p else b
        W = WB[b]
        wk = WK[b]
        acc = ACC[b]
        Rb = R[0] if shared_r else R[b]
        for kk in range(m):
            for j in range(3):
                aba_rows(parent, kind, fm, gravity, W, 1, 6, 2 + j, wk, acc)
                K.stage_state(j, kk, h, W, F, fr, ipar, Rb)
            aba_rows(parent, kind, fm, gravity, W, 1, 6, 5, wk, acc)
            K.combine(W, h, ns)
            k = k0 + kk + 1
            bad = False
            for i in range(ns):
                if not math.isfinite(W[0, i]):
                    bad = True
            if bad:
                status[b] = k
                break
            K.control(W, 1, 2, Rb, 3 * kk + 3, F, fr, ipar)
            if k % every == 0:
                r = k // every
                for i in range(ns):
                    XS[b, r, i] = W[0, i]
                for i in range(n):
                    US[b, r, i] = W[7, i]


ST_TAU = 4  # non-finite torque or adaptive rate at a sample (SAMPLED mode)


@njit(cache=True)
def sample_controller(rr, W, F, ipar, R):
    """SAMPLED mode: the controller at (t_k, x_k) (reference row rr); u held in W[7, :n],
    zdot held in W[2, 2n:]. Returns 0, or ST_TAU * CODE + the first non-finite joint."""
    n = ipar[K.I_N]
    ns = ipar[K.I_NS]
    for k in range(ns):
        W[1, k] = W[0, k]
    K.control(W, 1, 2, R, rr, F, 0, ipar)
    bad = False
    for k in range(2 * n, ns):
        if not math.isfinite(W[2, k]):
            bad = True
    for k in range(n):
        if not math.isfinite(W[7, k]):
            return ST_TAU * K.CODE + k
    if bad:
        return ST_TAU * K.CODE
    return 0


@njit(cache=True)
def run_sampled_chunk(
    m, k0, h, sub, W, F, ipar, R, rec, zrec, lim, parent, kind, fm, gravity, wk, acc
):
    """SAMPLED mode, steps k0 .. k0 + m - 1 (:class:`modarm.sim.config.ControlMode`).

    At k % sub == 0 the controller is evaluated once (u and zdot held); every step
    integrates the plant [q, qd] by RK4 with the held torque (friction recomputed at each
    stage), and z += T_s zdot after the sample's last step. Records step k (before it
    is integrated) when k % lim[3] == 0 / k % lim[4] == 0; checks as the reference loop.

    Returns:
        (steps completed, status) as :func:`run_chunk`; a failing sample at step k
        returns (k - k0, ST_TAU * CODE + joint).
    """
    n = ipar[K.I_N]
    ns = ipar[K.I_NS]
    nj = ipar[K.I_NJ]
    ts = sub * h
    h6 = h / 6.0
    every = int(lim[2])
    re = int(lim[3])
    ze = int(lim[4])
    for kk in range(m):
        k = k0 + kk
        if k % sub == 0:
            st = sample_controller(3 * kk, W, F, ipar, R)
            if st != 0:
                return kk, st
        if k % re == 0:
            i = k // re
            for c in range(2 * n):
                rec[i, c] = W[0, c]
            for c in range(n):
                rec[i, 2 * n + c] = W[7, c]
        if k % ze == 0:
            i = k // ze
            for c in range(ns - 2 * n):
                zrec[i, c] = W[0, 2 * n + c]
        for j in range(4):
            c = 0.0 if j == 0 else (0.5 * h if j < 3 else h)
            for i in range(2 * n):
                W[1, i] = W[0, i] + c * W[1 + j, i] if j > 0 else W[0, i]
            for i in range(n):
                b = i * nj
                qd = W[1, n + i]
                sg = 1.0 if qd > 0.0 else (-1.0 if qd < 0.0 else 0.0)
                W[6, i] = W[7, i] - (F[0, b + K.F_DAMPING] * qd + F[0, b + K.F_COULOMB] * sg)
                W[2 + j, i] = qd
            aba_rows(parent, kind, fm, gravity, W, 1, 6, 2 + j, wk, acc)
        for i in range(2 * n):
            W[0, i] = W[0, i] + (W[2, i] + 2.0 * W[3, i] + 2.0 * W[4, i] + W[5, i]) * h6
        if (k + 1) % sub == 0:
            for i in range(2 * n, ns):
                W[0, i] = W[0, i] + ts * W[2, i]
        for i in range(ns):
            if not math.isfinite(W[0, i]):
                return kk + 1, K.ST_NONFINITE * K.CODE + i
        if (k + 1) % every == 0:
            rr = 3 * kk + 3
            for i in range(n):
                if abs(W[0, i] - R[rr, i]) > lim[0]:
                    return kk + 1, K.ST_ERROR * K.CODE + i
            for i in range(n):
                if abs(W[0, n + i]) > lim[1]:
                    return kk + 1, K.ST_VELOCITY * K.CODE + i
    return m, 0
