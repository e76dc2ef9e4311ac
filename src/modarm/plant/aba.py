"""The articulated-body algorithm compiled with numba, for a whole RK4 loop without Python.

The plant of eq. (1), qdd = M(q)^-1 (tau - C(q, qd) qd - G(q)), by Featherstone's ABA in
Pinocchio's conventions (local frames, spatial motion [v; w], force [f; n], a_0 = -g,
rotor inertia ``model.armature`` added to the joint-space inertia D_i = S_i^T U_i), for
kinematic trees of 1-DOF joints: revolute and prismatic about any axis (Pinocchio's
RX, RY, RZ, RevoluteUnaligned, PX, PY, PZ, PrismaticUnaligned). It reproduces
``pinocchio.aba`` to rounding (about 1e-15 relative; the tests check 1e-12) and lets
the compiled driver (:mod:`modarm.sim.driver`, :mod:`modarm.sim.compiled`) run the closed
loop chunk by chunk in one compiled call.

Per joint i with parent p, placement ^pM_i = M_P,i M_J(q_i) (R, t), motion subspace S_i::

    pass 1: v_i = ^iX_p v_p + S_i qd_i,  c_i = v_i x (S_i qd_i),  IA_i = I_i,  pA_i = v_i x* I_i v_i
    pass 2: U_i = IA_i S_i,  D_i = S_i^T U_i + armature_i,  u_i = tau_i - S_i^T pA_i,
            IA_p += ^iX_p^T (IA_i - U_i U_i^T / D_i) ^iX_p,
            pA_p += ^pX_i^* (pA_i + (IA_i - U_i U_i^T / D_i) c_i + U_i u_i / D_i)
    pass 3: a_i = ^iX_p a_p + c_i,  qdd_i = (u_i - U_i^T a_i) / D_i,  a_i += S_i qdd_i

External forces (``pinocchio.aba(..., fext)``): after pass 1, pA_i -= f_ext,i, the wrench
[f; n] on body i expressed in joint i's frame at its origin. The table ``ext`` (one row
per joint, layout E_*) holds it in two parts: a wrench already in joint i's frame
(E_LOC), and a force F / torque T in world axes applied at a point r fixed in body i
(E_R, E_F, E_T), turned into joint i's frame at every call with the world rotation
^0R_i(q): f = ^0R_i^T F, n = ^0R_i^T T + r x f (wrench pulses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numba import njit

from modarm.errors import DimensionError

_AXES = {
    "JointModelRX": (0, (1.0, 0.0, 0.0)),
    "JointModelRY": (0, (0.0, 1.0, 0.0)),
    "JointModelRZ": (0, (0.0, 0.0, 1.0)),
    "JointModelPX": (1, (1.0, 0.0, 0.0)),
    "JointModelPY": (1, (0.0, 1.0, 0.0)),
    "JointModelPZ": (1, (0.0, 0.0, 1.0)),
}
_UNALIGNED = {"JointModelRevoluteUnaligned": 0, "JointModelPrismaticUnaligned": 1}

# per-joint float layout of CompiledModel.fm
M_R = 0  # R_P (row-major 3x3): rotation of the joint placement in the parent frame
M_P = 9  # t_P (3)
M_AX = 12  # axis (3)
M_I6 = 15  # spatial inertia 6x6 row-major (linear first)
M_ARM = 51  # armature
M_SIZE = 52
# per-joint work layout
W_R = 0  # R of ^pM_i (9)
W_P = 9  # t of ^pM_i (3)
W_V = 12  # v_i (6)
W_C = 18  # c_i (6)
W_IA = 24  # IA_i (36)
W_PA = 60  # pA_i (6)
W_U = 66  # U_i (6)
W_D = 72  # 1 / D_i
W_UU = 73  # u_i
W_A = 74  # a_i (6)
W_T = 80  # temporary 6x6 (36)
W_X = 116  # ^iX_p as a 6x6 matrix (36)
W_SIZE = 152
# per-joint layout of the external-wrench table ``ext`` (n, E_SIZE)
E_ON = 0  # 1.0: a wrench acts on this body now (0.0: the row is skipped)
E_LOC = 1  # wrench [f; n] in the joint's frame at its origin (6) [N, N.m]
E_R = 7  # point of the world-axes part, in the joint's frame (3) [m]
E_F = 10  # force in world axes (3) [N]
E_T = 13  # torque in world axes (3) [N.m]
E_SIZE = 16


class UnsupportedJointError(NotImplementedError):
    """The compiled ABA covers 1-DOF revolute / prismatic joints only (use pinocchio.aba)."""


@dataclass(frozen=True, eq=False)
class CompiledModel:
    """A Pinocchio model flattened for :func:`aba`.

    Attributes:
        parent: (n,) int64, parent joint index (-1 = the base).
        kind: (n,) int64, 0 revolute, 1 prismatic.
        fm: (n, M_SIZE) float64 joint placements, axes, spatial inertias, armature.
        gravity: (3,) [m/s^2].
    """

    parent: np.ndarray
    kind: np.ndarray
    fm: np.ndarray
    gravity: np.ndarray

    @property
    def n(self) -> int:
        return int(self.parent.size)

    def work(self) -> np.ndarray:
        """A work array for :func:`aba`, shape (n, W_SIZE)."""
        return np.zeros((self.n, W_SIZE))


def compile_model(model: pin.Model) -> CompiledModel:
    """Flatten ``model`` for the compiled ABA.

    Raises:
        UnsupportedJointError: a joint other than 1-DOF revolute / prismatic.
    """
    n = model.njoints - 1
    if model.nq != n or model.nv != n:
        raise UnsupportedJointError(
            f"compiled ABA needs one 1-DOF joint per body (nq = nv = {n}), got nq = "
            f"{model.nq}, nv = {model.nv}"
        )
    parent = np.zeros(n, dtype=np.int64)
    kind = np.zeros(n, dtype=np.int64)
    fm = np.zeros((n, M_SIZE))
    for i in range(1, model.njoints):
        j = model.joints[i]
        name = j.shortname()
        if j.idx_v != i - 1 or j.idx_q != i - 1:
            raise UnsupportedJointError(f"joint '{model.names[i]}': unexpected index layout")
        if name in _AXES:
            kind[i - 1], axis = _AXES[name]
        elif name in _UNALIGNED:
            kind[i - 1] = _UNALIGNED[name]
            axis = np.asarray(j.extract().axis, dtype=float)
        else:
            raise UnsupportedJointError(
                f"joint '{model.names[i]}' is {name}; the compiled ABA supports "
                + ", ".join(sorted([*_AXES, *_UNALIGNED]))
            )
        parent[i - 1] = model.parents[i] - 1
        pl = model.jointPlacements[i]
        row = fm[i - 1]
        row[M_R : M_R + 9] = np.asarray(pl.rotation).reshape(-1)
        row[M_P : M_P + 3] = np.asarray(pl.translation)
        row[M_AX : M_AX + 3] = axis
        row[M_I6 : M_I6 + 36] = np.asarray(model.inertias[i].matrix()).reshape(-1)
        row[M_ARM] = float(model.armature[i - 1])
    return CompiledModel(parent, kind, fm, np.array(model.gravity.linear, dtype=float))


@njit(cache=True, inline="always", _nrt=False)
def _act_inv(wk, i, src, sr, s0, dr, d0):
    """wk[dr, d0:d0+6] = ^iX_p src[sr, s0:s0+6] (motion): w' = R^T w, v' = R^T (v - t x w)."""
    t0, t1, t2 = wk[i, W_P], wk[i, W_P + 1], wk[i, W_P + 2]
    w0, w1, w2 = src[sr, s0 + 3], src[sr, s0 + 4], src[sr, s0 + 5]
    v0 = src[sr, s0] - (t1 * w2 - t2 * w1)
    v1 = src[sr, s0 + 1] - (t2 * w0 - t0 * w2)
    v2 = src[sr, s0 + 2] - (t0 * w1 - t1 * w0)
    for r in range(3):
        a, b, c = wk[i, W_R + r], wk[i, W_R + 3 + r], wk[i, W_R + 6 + r]  # column r of R
        wk[dr, d0 + r] = a * v0 + b * v1 + c * v2
        wk[dr, d0 + 3 + r] = a * w0 + b * w1 + c * w2


@njit(cache=True, inline="always", _nrt=False)
def _bias_acceleration(parent, gravity, wk, i):
    """wk[i, W_A:] = ^iX_p a_p + c_i, with a_0 = -g at the base (gravity as acceleration)."""
    p = parent[i]
    if p >= 0:
        _act_inv(wk, i, wk, p, W_A, i, W_A)
    else:
        # a_0 = -g; written into wk[i, W_T:] first (the root's temporaries are free)
        wk[i, W_T] = -gravity[0]
        wk[i, W_T + 1] = -gravity[1]
        wk[i, W_T + 2] = -gravity[2]
        wk[i, W_T + 3] = 0.0
        wk[i, W_T + 4] = 0.0
        wk[i, W_T + 5] = 0.0
        _act_inv(wk, i, wk, i, W_T, i, W_A)
    for k in range(6):
        wk[i, W_A + k] += wk[i, W_C + k]


@njit(cache=True, inline="always", _nrt=False)
def _force_to_parent(wk, i, p, acc):
    """wk[p, W_PA:] += ^pX_i^* acc[0:6] (force [f; n]): f' = R f, n' = R n + t x (R f)."""
    for r in range(3):
        a, b, c = wk[i, W_R + 3 * r], wk[i, W_R + 3 * r + 1], wk[i, W_R + 3 * r + 2]
        acc[6 + r] = a * acc[0] + b * acc[1] + c * acc[2]
        acc[9 + r] = a * acc[3] + b * acc[4] + c * acc[5]
    t0, t1, t2 = wk[i, W_P], wk[i, W_P + 1], wk[i, W_P + 2]
    wk[p, W_PA] += acc[6]
    wk[p, W_PA + 1] += acc[7]
    wk[p, W_PA + 2] += acc[8]
    wk[p, W_PA + 3] += acc[9] + t1 * acc[8] - t2 * acc[7]
    wk[p, W_PA + 4] += acc[10] + t2 * acc[6] - t0 * acc[8]
    wk[p, W_PA + 5] += acc[11] + t0 * acc[7] - t1 * acc[6]


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _kinematics(parent, kind, fm, y, wk, acc):
    """Pass 1 of ABA and RNEA: placements ^pM_i, v_i, c_i, IA_i = I_i, pA_i = v_i x* I_i v_i.

    q = y[:n] [rad or m], qd = y[n:2n].
    """
    n = parent.size
    for i in range(n):
        p = parent[i]
        ax0, ax1, ax2 = fm[i, M_AX], fm[i, M_AX + 1], fm[i, M_AX + 2]
        x = y[i]
        if kind[i] == 0:
            cq = math.cos(x)
            sq = math.sin(x)
            cc = 1.0 - cq
            j00 = cq + cc * ax0 * ax0
            j11 = cq + cc * ax1 * ax1
            j22 = cq + cc * ax2 * ax2
            j01 = cc * ax0 * ax1 - sq * ax2
            j10 = cc * ax0 * ax1 + sq * ax2
            j02 = cc * ax0 * ax2 + sq * ax1
            j20 = cc * ax0 * ax2 - sq * ax1
            j12 = cc * ax1 * ax2 - sq * ax0
            j21 = cc * ax1 * ax2 + sq * ax0
            for r in range(3):
                a, b, c = fm[i, M_R + 3 * r], fm[i, M_R + 3 * r + 1], fm[i, M_R + 3 * r + 2]
                wk[i, W_R + 3 * r] = a * j00 + b * j10 + c * j20
                wk[i, W_R + 3 * r + 1] = a * j01 + b * j11 + c * j21
                wk[i, W_R + 3 * r + 2] = a * j02 + b * j12 + c * j22
                wk[i, W_P + r] = fm[i, M_P + r]
        else:
            for r in range(3):
                a, b, c = fm[i, M_R + 3 * r], fm[i, M_R + 3 * r + 1], fm[i, M_R + 3 * r + 2]
                for k in range(3):
                    wk[i, W_R + 3 * r + k] = fm[i, M_R + 3 * r + k]
                wk[i, W_P + r] = fm[i, M_P + r] + (a * ax0 + b * ax1 + c * ax2) * x
        # v_i = iXp v_p + S qd_i (the base does not move)
        if p >= 0:
            _act_inv(wk, i, wk, p, W_V, i, W_V)
        else:
            for k in range(6):
                wk[i, W_V + k] = 0.0
        vd = y[n + i]
        off = 3 if kind[i] == 0 else 0
        wk[i, W_V + off] += ax0 * vd
        wk[i, W_V + off + 1] += ax1 * vd
        wk[i, W_V + off + 2] += ax2 * vd
        # c_i = v_i x vJ, vJ = S qd
        v0, v1, v2 = wk[i, W_V], wk[i, W_V + 1], wk[i, W_V + 2]
        w0, w1, w2 = wk[i, W_V + 3], wk[i, W_V + 4], wk[i, W_V + 5]
        if kind[i] == 0:
            b0, b1, b2 = ax0 * vd, ax1 * vd, ax2 * vd  # angular part of vJ
            # [w x 0 + v x b; w x b]
            wk[i, W_C] = v1 * b2 - v2 * b1
            wk[i, W_C + 1] = v2 * b0 - v0 * b2
            wk[i, W_C + 2] = v0 * b1 - v1 * b0
            wk[i, W_C + 3] = w1 * b2 - w2 * b1
            wk[i, W_C + 4] = w2 * b0 - w0 * b2
            wk[i, W_C + 5] = w0 * b1 - w1 * b0
        else:
            b0, b1, b2 = ax0 * vd, ax1 * vd, ax2 * vd  # linear part of vJ
            wk[i, W_C] = w1 * b2 - w2 * b1
            wk[i, W_C + 1] = w2 * b0 - w0 * b2
            wk[i, W_C + 2] = w0 * b1 - w1 * b0
            wk[i, W_C + 3] = 0.0
            wk[i, W_C + 4] = 0.0
            wk[i, W_C + 5] = 0.0
        # IA = I, pA = v x* (I v)
        for k in range(36):
            wk[i, W_IA + k] = fm[i, M_I6 + k]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += fm[i, M_I6 + 6 * r + k] * wk[i, W_V + k]
            acc[r] = s  # h = I v = [f; n]
        f0, f1, f2, n0, n1, n2 = acc[0], acc[1], acc[2], acc[3], acc[4], acc[5]
        # [w x f; w x n + v x f]
        wk[i, W_PA] = w1 * f2 - w2 * f1
        wk[i, W_PA + 1] = w2 * f0 - w0 * f2
        wk[i, W_PA + 2] = w0 * f1 - w1 * f0
        wk[i, W_PA + 3] = w1 * n2 - w2 * n1 + v1 * f2 - v2 * f1
        wk[i, W_PA + 4] = w2 * n0 - w0 * n2 + v2 * f0 - v0 * f2
        wk[i, W_PA + 5] = w0 * n1 - w1 * n0 + v0 * f1 - v1 * f0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def _external_wrench(parent, wk, ext, i):
    """pA_i -= f_ext,i from row i of ``ext`` (after pass 1: wk holds ^pR_i).

    ^0R_i = ^0R_p ^pR_i is formed in wk[i, W_T:W_T+9] by walking up the chain
    (wk[i, W_T+9:W_T+18] is the product's scratch; both are free until pass 2)."""
    for k in range(9):
        wk[i, W_T + k] = wk[i, W_R + k]
    p = parent[i]
    while p >= 0:
        for r in range(3):
            for c in range(3):
                s = 0.0
                for m in range(3):
                    s += wk[p, W_R + 3 * r + m] * wk[i, W_T + 3 * m + c]
                wk[i, W_T + 9 + 3 * r + c] = s
        for k in range(9):
            wk[i, W_T + k] = wk[i, W_T + 9 + k]
        p = parent[p]
    for c in range(3):  # f = R^T F, n = R^T T (column c of R)
        a, b, d = wk[i, W_T + c], wk[i, W_T + 3 + c], wk[i, W_T + 6 + c]
        wk[i, W_T + 9 + c] = a * ext[i, E_F] + b * ext[i, E_F + 1] + d * ext[i, E_F + 2]
        wk[i, W_T + 12 + c] = a * ext[i, E_T] + b * ext[i, E_T + 1] + d * ext[i, E_T + 2]
    f0, f1, f2 = wk[i, W_T + 9], wk[i, W_T + 10], wk[i, W_T + 11]
    r0, r1, r2 = ext[i, E_R], ext[i, E_R + 1], ext[i, E_R + 2]
    wk[i, W_PA] -= f0 + ext[i, E_LOC]
    wk[i, W_PA + 1] -= f1 + ext[i, E_LOC + 1]
    wk[i, W_PA + 2] -= f2 + ext[i, E_LOC + 2]
    wk[i, W_PA + 3] -= wk[i, W_T + 12] + (r1 * f2 - r2 * f1) + ext[i, E_LOC + 3]
    wk[i, W_PA + 4] -= wk[i, W_T + 13] + (r2 * f0 - r0 * f2) + ext[i, E_LOC + 4]
    wk[i, W_PA + 5] -= wk[i, W_T + 14] + (r0 * f1 - r1 * f0) + ext[i, E_LOC + 5]


@njit(cache=True, error_model="numpy", _nrt=False)
def aba(parent, kind, fm, gravity, y, tau, out, wk, acc, ext):
    """qdd = ABA(q, qd, tau, f_ext) with q = y[:n], qd = y[n:2n], tau (n,) [N.m].

    Writes qdd [rad/s^2] into out[n:2n] (the closed-loop derivative's layout); wk
    (n, W_SIZE) and acc (12,) are work; ``ext`` (n, E_SIZE) the external wrenches (rows
    with E_ON = 0 are skipped; shape (0, E_SIZE): none). Same conventions and result as
    ``pinocchio.aba`` (see the module docstring).
    """
    n = parent.size
    _kinematics(parent, kind, fm, y, wk, acc)
    if ext.shape[0] > 0:
        for i in range(n):
            if ext[i, E_ON] != 0.0:
                _external_wrench(parent, wk, ext, i)
    # pass 2
    for i in range(n - 1, -1, -1):
        ax0, ax1, ax2 = fm[i, M_AX], fm[i, M_AX + 1], fm[i, M_AX + 2]
        off = 3 if kind[i] == 0 else 0
        for r in range(6):
            b = W_IA + 6 * r + off
            wk[i, W_U + r] = wk[i, b] * ax0 + wk[i, b + 1] * ax1 + wk[i, b + 2] * ax2
        d = (
            wk[i, W_U + off] * ax0
            + wk[i, W_U + off + 1] * ax1
            + wk[i, W_U + off + 2] * ax2
            + fm[i, M_ARM]
        )
        dinv = 1.0 / d
        wk[i, W_D] = dinv
        uu = tau[i] - (
            wk[i, W_PA + off] * ax0 + wk[i, W_PA + off + 1] * ax1 + wk[i, W_PA + off + 2] * ax2
        )
        wk[i, W_UU] = uu
        p = parent[i]
        if p < 0:
            continue
        # Ia = IA - U U^T / D (in place), pa = pA + Ia c + U u / D
        for r in range(6):
            ur = wk[i, W_U + r] * dinv
            for k in range(6):
                wk[i, W_IA + 6 * r + k] -= ur * wk[i, W_U + k]
        ud = uu * dinv
        for r in range(6):
            s = wk[i, W_PA + r] + wk[i, W_U + r] * ud
            for k in range(6):
                s += wk[i, W_IA + 6 * r + k] * wk[i, W_C + k]
            acc[r] = s
        _force_to_parent(wk, i, p, acc)  # pA_p += pXi^* pa
        # IA_p += X^T Ia X with X = iXp = [[E, -E [t]x], [0, E]], E = R^T
        t0, t1, t2 = wk[i, W_P], wk[i, W_P + 1], wk[i, W_P + 2]
        for k in range(36):
            wk[i, W_X + k] = 0.0
        for m in range(3):
            for k in range(3):
                e = wk[i, W_R + 3 * k + m]  # E[m, k] = R[k, m]
                wk[i, W_X + 6 * m + k] = e
                wk[i, W_X + 6 * (3 + m) + 3 + k] = e
        for m in range(3):
            # row m of -E [t]x, with E[m, :] = (e0, e1, e2)
            e0, e1, e2 = wk[i, W_R + m], wk[i, W_R + 3 + m], wk[i, W_R + 6 + m]
            wk[i, W_X + 6 * m + 3] = -(e1 * t2 - e2 * t1)
            wk[i, W_X + 6 * m + 4] = -(e2 * t0 - e0 * t2)
            wk[i, W_X + 6 * m + 5] = -(e0 * t1 - e1 * t0)
        # (X[3:6, 0:3] = 0, and the result is symmetric: only k >= r is formed)
        for r in range(6):
            for k in range(6):
                s = 0.0
                for m in range(3 if k < 3 else 6):
                    s += wk[i, W_IA + 6 * r + m] * wk[i, W_X + 6 * m + k]
                wk[i, W_T + 6 * r + k] = s
        for r in range(6):
            for k in range(r, 6):
                s = 0.0
                for m in range(3 if r < 3 else 6):
                    s += wk[i, W_X + 6 * m + r] * wk[i, W_T + 6 * m + k]
                wk[p, W_IA + 6 * r + k] += s
                if k != r:
                    wk[p, W_IA + 6 * k + r] += s
    # pass 3
    for i in range(n):
        _bias_acceleration(parent, gravity, wk, i)
        s = 0.0
        for k in range(6):
            s += wk[i, W_U + k] * wk[i, W_A + k]
        qdd = (wk[i, W_UU] - s) * wk[i, W_D]
        out[n + i] = qdd
        off = 3 if kind[i] == 0 else 0
        wk[i, W_A + off] += fm[i, M_AX] * qdd
        wk[i, W_A + off + 1] += fm[i, M_AX + 1] * qdd
        wk[i, W_A + off + 2] += fm[i, M_AX + 2] * qdd


@njit(cache=True, error_model="numpy", _nrt=False)
def rnea(parent, kind, fm, gravity, y, a, out, wk, acc):
    """tau = RNEA(q, qd, a) = M(q) a + C(q, qd) qd + G(q) (+ armature a), into out[:n] [N.m].

    q = y[:n], qd = y[n:2n], a (n,): joint accelerations. Per joint, after pass 1:
    a_i = ^iX_p a_p + c_i + S_i a_i (a_0 = -g), f_i = I_i a_i + pA_i, then from the
    leaves tau_i = S_i^T f_i + armature_i a_i and f_p += ^pX_i^* f_i, as ``pinocchio.rnea``.
    """
    n = parent.size
    _kinematics(parent, kind, fm, y, wk, acc)
    for i in range(n):
        _bias_acceleration(parent, gravity, wk, i)
        off = 3 if kind[i] == 0 else 0
        wk[i, W_A + off] += fm[i, M_AX] * a[i]
        wk[i, W_A + off + 1] += fm[i, M_AX + 1] * a[i]
        wk[i, W_A + off + 2] += fm[i, M_AX + 2] * a[i]
        # f_i = I a_i + pA_i, kept in pA_i
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += fm[i, M_I6 + 6 * r + k] * wk[i, W_A + k]
            wk[i, W_PA + r] += s
    for i in range(n - 1, -1, -1):
        off = 3 if kind[i] == 0 else 0
        out[i] = (
            fm[i, M_AX] * wk[i, W_PA + off]
            + fm[i, M_AX + 1] * wk[i, W_PA + off + 1]
            + fm[i, M_AX + 2] * wk[i, W_PA + off + 2]
            + fm[i, M_ARM] * a[i]
        )
        p = parent[i]
        if p < 0:
            continue
        for k in range(6):
            acc[k] = wk[i, W_PA + k]
        _force_to_parent(wk, i, p, acc)  # f_p += pXi^* f_i


def _vectors(cm: CompiledModel, **named: object) -> list[np.ndarray]:
    """The named vectors as contiguous float arrays of shape (n,) (DimensionError naming one
    that is not)."""
    out = []
    for name, v in named.items():
        a = np.ascontiguousarray(v, dtype=float)
        if a.shape != (cm.n,):
            raise DimensionError(name, (cm.n,), a.shape)
        out.append(a)
    return out


def no_wrench(n: int = 0) -> np.ndarray:
    """An external-wrench table for :func:`aba` with nothing on it, shape (n, E_SIZE)."""
    return np.zeros((n, E_SIZE))


def forward_dynamics(
    cm: CompiledModel, q: object, qd: object, tau: object, ext: np.ndarray | None = None
) -> np.ndarray:
    """qdd = ABA(q, qd, tau[, ext]) with the compiled kernel, shape (n,) [rad/s^2] (for
    tests); ``ext``: an (n, E_SIZE) external-wrench table (None: none)."""
    q, qd, tau = _vectors(cm, q=q, qd=qd, tau=tau)
    ext = no_wrench() if ext is None else np.ascontiguousarray(ext, dtype=float)
    out = np.zeros(2 * cm.n)
    aba(
        cm.parent,
        cm.kind,
        cm.fm,
        cm.gravity,
        np.concatenate((q, qd)),
        tau,
        out,
        cm.work(),
        np.zeros(12),
        ext,
    )
    return out[cm.n :].copy()


def inverse_dynamics(cm: CompiledModel, q: object, qd: object, a: object) -> np.ndarray:
    """tau = RNEA(q, qd, a) with the compiled kernel, shape (n,) [N.m] (for tests)."""
    q, qd, a = _vectors(cm, q=q, qd=qd, a=a)
    out = np.zeros(cm.n)
    rnea(
        cm.parent,
        cm.kind,
        cm.fm,
        cm.gravity,
        np.concatenate((q, qd)),
        a,
        out,
        cm.work(),
        np.zeros(12),
    )
    return out
