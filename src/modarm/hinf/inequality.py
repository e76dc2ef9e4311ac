"""Eq. (44) term by term on [t0, T], the residual set of eq. (43), Assumption 3, L2 gain.

Integrating eq. (42) over [t0, T] (the paper does it for t0 = 0) gives

    2 V(T) + int_t0^T e^T Q e dt <= 2 V(t0) + rho^2 int_t0^T |w|^2 dt                 (44)

with (eq. 31) V = sum_i [e_i^T P_i e_i / 2 + |theta~_if|^2 / (2 eta_f)
+ |theta~_ig|^2 / (2 eta_g) + |theta~_ip|^2 / (2 eta_p)], theta~ = theta* - theta
(eq. 22-24), e^T Q e = sum_i e_i^T Q_i e_i and |w|^2 = sum_i w_i^2 (eq. 21). For t0 = 0,
V(0) (mostly its theta~ terms) dominates both sides; on [5, T] and [10, T] it no longer
does, which makes the check discriminating.

Eq. (43): V decreases outside Omega_e = {e : |e| <= rho |w| / sqrt(lambda_min(Q))}
(|e| the Euclidean norm of the stacked e = [e_1, ..., e_n], Q = diag(Q_1, ..., Q_n));
:attr:`WindowTerms.inside_residual_set` is the fraction of [t0, T] spent inside it.

Assumption 3 (w in L_2T): :func:`w_l2_norms` gives |w|_{L2[0, T']} at several T'.

L2 gain from w to e in the Q-norm on [t0, T]: |e|_Q / |w| with
|e|_Q^2 = int e^T Q e dt and |w|^2 = int |w|^2 dt; (44) bounds it by rho when V(t0) <= V(T).

Quadrature: the trapezoidal rule on the record (the caller's record rate, e.g. every RK4
step); :func:`half_rate_difference` repeats it on every second sample to estimate the
quadrature error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.errors import VerificationError
from modarm.hinf.constants import law_constants
from modarm.hinf.disturbance import OptimalParameters

V_PARTS = ("e", "theta_f", "theta_g", "theta_p")
"""The four sums of eq. (31): e^T P e / 2 and the three |theta~|^2 / (2 eta) terms."""


def cumulative_trapezoid(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """int_t[0]^t[k] y dt by the trapezoidal rule, shape (K,) (0 at k = 0)."""
    out = np.zeros(t.size)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def tracking_cost(e0: np.ndarray, e1: np.ndarray, q: np.ndarray) -> np.ndarray:
    """e^T Q e = sum_i e_i^T Q_i e_i with e_i = [e_i0, ed_i0], shape (K,) [Q-units]."""
    return (
        q[0, 0] * (e0 * e0).sum(axis=1)
        + 2.0 * q[0, 1] * (e0 * e1).sum(axis=1)
        + q[1, 1] * (e1 * e1).sum(axis=1)
    )


def lyapunov_parts(
    controller: object,
    theta: OptimalParameters,
    e0: np.ndarray,
    e1: np.ndarray,
    z: np.ndarray,
) -> dict[str, np.ndarray]:
    """The four sums of V (eq. 31), each shape (K,), at K samples of e0, e1 (K, n), z (K, m);
    each joint with its own P_i and eta_i (:func:`~modarm.hinf.constants.law_constants`)."""
    c = law_constants(controller)
    jc = c.joint
    parts = {k: np.zeros(e0.shape[0]) for k in V_PARTS}
    if np.all(c.p == c.p[0]):
        parts["e"] = 0.5 * tracking_cost(e0, e1, c.p[0])
    else:
        for i in range(c.n):
            parts["e"] += 0.5 * tracking_cost(e0[:, i : i + 1], e1[:, i : i + 1], c.p[i])
    for i in range(c.n):
        zi = z[:, c.slices[i]]
        for key, sl, star, eta in (
            ("theta_f", jc.slice_f, theta.theta_f[i], c.eta_f[i]),
            ("theta_g", jc.slice_g, theta.theta_g[i], c.eta_g[i]),
            ("theta_p", jc.slice_p, theta.theta_p[i], c.eta_p[i]),
        ):
            parts[key] += ((star - zi[:, sl]) ** 2).sum(axis=1) / (2.0 * eta)  # (22)-(24)
    return parts


@dataclass(frozen=True)
class WindowTerms:
    """Every term of eq. (44) on [t0, T], eq. (43) and the L2 gain on the same window.

    Attributes:
        t0, t_end: the window [s].
        v_t0, v_end: the parts of V (eq. 31) at t0 and T, keys :data:`V_PARTS`.
        int_eqe: int e^T Q e dt over the window.
        int_w2: int |w|^2 dt over the window [rad^2/s^3].
        rho: the attenuation level (per-joint levels: the largest rho_i).
        inside_residual_set: fraction of the window with |e| <= rho |w| / sqrt(lambda_min(Q)).
        min_margin: min over the z-record times T' > t0 of RHS - LHS on [t0, T']
            (at T' = t0 both sides are 2 V(t0)).
        int_rho2_w2: int sum_i rho_i^2 w_i^2 dt for per-joint levels (None: rho^2 int_w2).
    """

    t0: float
    t_end: float
    v_t0: dict
    v_end: dict
    int_eqe: float
    int_w2: float
    rho: float
    inside_residual_set: float
    min_margin: float
    int_rho2_w2: float | None = None

    @property
    def two_v_t0(self) -> float:
        """2 V(t0)."""
        return 2.0 * sum(self.v_t0.values())

    @property
    def two_v_end(self) -> float:
        """2 V(T)."""
        return 2.0 * sum(self.v_end.values())

    @property
    def rho2_int_w2(self) -> float:
        """rho^2 int |w|^2 dt (per-joint levels: int sum_i rho_i^2 w_i^2 dt)."""
        if self.int_rho2_w2 is not None:
            return self.int_rho2_w2
        return self.rho**2 * self.int_w2

    @property
    def lhs(self) -> float:
        """2 V(T) + int e^T Q e dt."""
        return self.two_v_end + self.int_eqe

    @property
    def rhs(self) -> float:
        """2 V(t0) + rho^2 int |w|^2 dt."""
        return self.two_v_t0 + self.rho2_int_w2

    @property
    def margin(self) -> float:
        return self.rhs - self.lhs

    @property
    def holds(self) -> bool:
        """(44) at T, and at every z-record time in the window."""
        return self.margin >= 0.0 and self.min_margin >= 0.0

    @property
    def integrals_alone_hold(self) -> bool:
        """int e^T Q e <= rho^2 int |w|^2, i.e. (44) without the decrease of V."""
        return self.int_eqe <= self.rho2_int_w2

    @property
    def e_norm(self) -> float:
        """|e|_Q on the window, sqrt(int e^T Q e dt)."""
        return float(np.sqrt(self.int_eqe))

    @property
    def w_norm(self) -> float:
        """|w|_L2 on the window [rad/s^1.5]."""
        return float(np.sqrt(self.int_w2))

    @property
    def gain(self) -> float:
        """Measured L2 gain |e|_Q / |w| on the window."""
        return self.e_norm / self.w_norm if self.w_norm > 0.0 else float("inf")

    def to_dict(self) -> dict:
        return {
            "t0": self.t0,
            "T": self.t_end,
            "2V(t0)": self.two_v_t0,
            "2V(T)": self.two_v_end,
            "int_eQe": self.int_eqe,
            "rho2_int_w2": self.rho2_int_w2,
            "int_w2": self.int_w2,
            "lhs": self.lhs,
            "rhs": self.rhs,
            "margin": self.margin,
            "min_margin": self.min_margin,
            "holds": self.holds,
            "integrals_alone_hold": self.integrals_alone_hold,
            "V_t0_parts": dict(self.v_t0),
            "V_T_parts": dict(self.v_end),
            "inside_residual_set": self.inside_residual_set,
            "l2_gain": {"e_norm_Q": self.e_norm, "w_norm": self.w_norm, "gain": self.gain},
        }


def _index(t: np.ndarray, when: float, label: str) -> int:
    k = int(np.argmin(np.abs(t - when)))
    if abs(t[k] - when) > 1e-9 * max(1.0, abs(when)):
        raise VerificationError(f"{label} = {when} s is not a record time")
    return k


def window_terms(
    t: np.ndarray,
    eqe: np.ndarray,
    w2: np.ndarray,
    residual: np.ndarray,
    t_z: np.ndarray,
    v: dict[str, np.ndarray],
    rho: float,
    t0: float,
    rho2_w2: np.ndarray | None = None,
) -> WindowTerms:
    """The terms of eq. (44) on [t0, t[-1]].

    Args:
        t: record times (N,) [s]; eqe, w2: e^T Q e and |w|^2 at t, (N,);
        residual: 1.0 where |e| <= rho |w| / sqrt(lambda_min(Q)), else 0.0, (N,).
        t_z: controller-state record times (Nz,), a subset of t; v: :func:`lyapunov_parts`
            at t_z.
        rho: the attenuation level. t0: window start, a time of both records [s].
        rho2_w2: sum_i rho_i^2 w_i^2 at t, (N,), for per-joint levels (None: rho^2 w2).
    """
    k0 = _index(t, t0, "t0")
    kz0 = _index(t_z, t0, "t0")
    if abs(t_z[-1] - t[-1]) > 1e-9:
        raise VerificationError("the controller-state record does not end at the last sample")
    tt = t[k0:]
    c_eqe = cumulative_trapezoid(eqe[k0:], tt)
    c_w2 = cumulative_trapezoid(w2[k0:], tt)
    c_rw2 = rho**2 * c_w2 if rho2_w2 is None else cumulative_trapezoid(rho2_w2[k0:], tt)
    frac = cumulative_trapezoid(residual[k0:], tt)[-1] / (tt[-1] - tt[0]) if tt.size > 1 else 1.0
    # (44) at every z-record time T' >= t0
    idx = np.searchsorted(tt, t_z[kz0:])
    idx = np.clip(idx, 0, tt.size - 1)
    if not np.allclose(tt[idx], t_z[kz0:], atol=1e-12):
        raise VerificationError("controller-state record times are not record times")
    vz = sum(v.values())[kz0:]
    margin = ((2 * vz[0] + c_rw2[idx]) - (2 * vz + c_eqe[idx]))[1:]
    return WindowTerms(
        float(t0),
        float(t[-1]),
        {k: float(a[kz0]) for k, a in v.items()},
        {k: float(a[-1]) for k, a in v.items()},
        float(c_eqe[-1]),
        float(c_w2[-1]),
        float(rho),
        float(frac),
        float(margin.min()) if margin.size else 0.0,
        None if rho2_w2 is None else float(c_rw2[-1]),
    )


def w_l2_norms(t: np.ndarray, w2: np.ndarray, times: tuple[float, ...]) -> dict[str, float]:
    """Assumption 3: |w|_{L2[0, T']} = sqrt(int_0^T' |w|^2 dt) at the record times nearest
    ``times`` (those inside the run) [rad/s^1.5]."""
    c = cumulative_trapezoid(w2, t)
    out = {}
    for tc in times:
        if tc <= t[-1] + 1e-12:
            out[f"{tc:g}"] = float(np.sqrt(c[int(np.argmin(np.abs(t - tc)))]))
    return out


def half_rate_difference(t: np.ndarray, y: np.ndarray) -> float:
    """Relative change of int y dt when every second record sample is dropped (endpoints
    kept): an estimate of the trapezoidal rule's error on the full record."""
    full = cumulative_trapezoid(y, t)[-1]
    keep = np.arange(0, t.size, 2)
    if keep[-1] != t.size - 1:
        keep = np.append(keep, t.size - 1)
    half = cumulative_trapezoid(y[keep], t[keep])[-1]
    return float(abs(half - full) / abs(full)) if full != 0.0 else 0.0
