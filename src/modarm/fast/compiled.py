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
