"""The closed loop with the compiled plant: whole chunks of RK4 steps in one numba call.

Same RK4 stages, controller, recording and divergence rules as the per-stage loop of
:mod:`modarm.fast.loop`, with ``pinocchio.aba`` replaced by the compiled ABA of
:mod:`modarm.fast.aba` (equal to rounding). Python only samples the reference for
each chunk of steps, so the cost per step is the controller and the plant alone.
"""

from __future__ import annotations

from numba import njit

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
