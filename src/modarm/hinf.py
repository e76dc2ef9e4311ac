"""The H-infinity tracking inequality (44), evaluated along a closed-loop run.

    2 V(T) + int_0^T e^T Q e dt <= 2 V(0) + rho^2 int_0^T ||w||^2 dt            (44)

with (eq. 31) V = sum_i [e_i^T P_i e_i / 2 + |theta~_if|^2 / (2 eta_f)
+ |theta~_ig|^2 / (2 eta_g) + |theta~_ip|^2 / (2 eta_p)], theta~ = theta* - theta
(eq. 22-24) and w_i = |w_i1| + |w_i2| (eq. 19-21).

theta* is not known in closed form; it is estimated on the visited states:

* theta_if*, theta_ig*: fit of the true f_i, g_i of the decomposition (eq. 5) on the
  controller's own bases over the visited states, giving
  w_i1 = (f_i - f_hat_i*) + (g_i - g_hat_i*) u_i (eq. 19);
* theta_ip*: d_ij from the Assumption 2 LP along the run (eq. 13), p_i = n max d_ij E_i
  (eq. 18), fit of p_i on xi_p(|s_i|), w_i2 = p_i - p_hat_i* (eq. 20).

Eq. (16)-(18) take theta* inside bounded sets Omega; the fits are therefore ridge
least squares, argmin |X theta - y|^2 + lam |theta|^2 with lam = ``ridge`` x
mean(diag X^T X), so that basis functions the run never visits do not get
arbitrary coefficients (which would inflate V(0) and V(T) alike).

The integrals use the trapezoidal rule on the controller-state record (every
``state_record_every`` steps). The report gives both sides as functions of T and
the margin RHS - LHS (>= 0 means (44) holds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.control.decentralized import DecentralizedController
from modarm.decomposition import (
    Decomposition,
    assumption2_weights,
    filtered_error,
    interconnection_bound_along,
)
from modarm.errors import VerificationError
from modarm.plant import Plant
from modarm.results import SimulationResult


@dataclass(frozen=True, eq=False)
class HinfReport:
    """Both sides of eq. (44) along a run.

    Attributes:
        t: times (K,) [s]. lhs, rhs: 2V(T) + int e^T Q e, 2V(0) + rho^2 int |w|^2, (K,).
        v: V(t) of eq. (31), (K,). strength: max_ij d_ij of eq. (13).
        w_rms: RMS of w_i per joint, (n,).
    """

    t: np.ndarray
    lhs: np.ndarray
    rhs: np.ndarray
    v: np.ndarray
    strength: float
    w_rms: np.ndarray

    @property
    def margin(self) -> np.ndarray:
        """RHS - LHS along the run, (K,)."""
        return self.rhs - self.lhs

    @property
    def holds(self) -> bool:
        """True if (44) holds at every T of the record."""
        return bool(np.all(self.margin >= 0.0))

    def to_dict(self) -> dict:
        return {
            "T": float(self.t[-1]),
            "lhs_T": float(self.lhs[-1]),
            "rhs_T": float(self.rhs[-1]),
            "margin_T": float(self.margin[-1]),
            "min_margin": float(self.margin.min()),
            "min_relative_margin": float((self.margin / self.rhs).min()),
            "V0": float(self.v[0]),
            "VT": float(self.v[-1]),
            "interconnection_strength": self.strength,
            "w_rms": self.w_rms.tolist(),
            "holds": self.holds,
        }


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))
    return out


def ridge_fit(x: np.ndarray, y: np.ndarray, ridge: float = 1e-3) -> np.ndarray:
    """argmin |x theta - y|^2 + lam |theta|^2, lam = ridge x mean(diag(x^T x))."""
    xtx = x.T @ x
    lam = ridge * float(np.mean(np.diag(xtx)))
    return np.linalg.solve(xtx + lam * np.eye(xtx.shape[0]), x.T @ y)


def hinf_check(
    result: SimulationResult,
    plant: Plant,
    controller: DecentralizedController,
    decomposition: Decomposition | None = None,
    *,
    ridge: float = 1e-3,
    stride: int = 1,
) -> HinfReport:
    """Evaluate eq. (44) along ``result`` (a run of ``controller`` on ``plant``).

    Args:
        ridge: relative ridge weight of the theta* fits.
        stride: use every ``stride``-th sample of the controller-state record.
    """
    if not isinstance(controller, DecentralizedController):
        raise VerificationError("the H-infinity check applies to the fuzzy controller only")
    idx = np.searchsorted(result.t, result.t_z)
    idx = np.clip(idx, 0, result.t.size - 1)
    if not np.allclose(result.t[idx], result.t_z, atol=1e-12):
        raise VerificationError(
            "controller-state record times are not a subset of the state record times; "
            "use record_every dividing state_record_every"
        )
    keep = np.arange(0, result.t_z.size, max(1, int(stride)))
    if keep[-1] != result.t_z.size - 1:
        keep = np.append(keep, result.t_z.size - 1)
    idx = idx[keep]
    t = result.t_z[keep]
    q, qd, u, z = result.q[idx], result.qd[idx], result.tau[idx], result.z[keep]
    e0, e1 = result.e[idx], result.ed[idx]
    prm = controller.params
    n = plant.n
    dec = decomposition if decomposition is not None else Decomposition.from_plant(plant)
    qdd = plant.forward_dynamics_batch(q, qd, u + np.array([plant.friction_torque(v) for v in qd]))
    jc = controller.joints[0]
    p = prm.p
    s = filtered_error(e0, e1, p)
    bound = interconnection_bound_along(dec, q, qd, qdd, s)
    strength = float(bound.strength)
    p_true = n * strength * assumption2_weights(s)  # eq. (18), (T, n)
    w = np.empty((t.size, n))
    v = np.zeros(t.size)
    for i, sub in enumerate(dec.subsystems):
        xf = jc.basis_f.xi_batch(np.column_stack([q[:, i], qd[:, i]]))
        xg = jc.basis_g.xi_batch(q[:, i])
        xp = jc.basis_p.xi_batch(np.abs(s[:, i]))
        f_true, g_true = sub.f(q[:, i], qd[:, i]), sub.g(q[:, i])
        theta_f = ridge_fit(xf, f_true, ridge)
        theta_g = ridge_fit(xg, g_true, ridge)
        theta_p = ridge_fit(xp, p_true[:, i], ridge)
        w1 = (f_true - xf @ theta_f) + (g_true - xg @ theta_g) * u[:, i]  # (19)
        w2 = p_true[:, i] - xp @ theta_p  # (20)
        w[:, i] = np.abs(w1) + np.abs(w2)  # (21)
        zi = z[:, controller.joint_slice(i)]
        dtf = theta_f - zi[:, jc.slice_f]
        dtg = theta_g - zi[:, jc.slice_g]
        dtp = theta_p - zi[:, jc.slice_p]
        ei = np.stack([e0[:, i], e1[:, i]], axis=1)
        v += (
            0.5 * np.einsum("ka,ab,kb->k", ei, p, ei)
            + (dtf**2).sum(axis=1) / (2 * prm.eta_f)
            + (dtg**2).sum(axis=1) / (2 * prm.eta_g)
            + (dtp**2).sum(axis=1) / (2 * prm.eta_p)
        )
    qm = np.asarray(prm.q)
    eqe = sum(
        np.einsum(
            "ka,ab,kb->k", np.stack([e0[:, i], e1[:, i]], 1), qm, np.stack([e0[:, i], e1[:, i]], 1)
        )
        for i in range(n)
    )
    lhs = 2 * v + _cumtrapz(eqe, t)
    rhs = 2 * v[0] + prm.rho**2 * _cumtrapz((w**2).sum(axis=1), t)
    return HinfReport(t, lhs, rhs, v, strength, np.sqrt((w**2).mean(axis=0)))
