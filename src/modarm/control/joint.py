"""The per-joint decentralized adaptive fuzzy controller, eq. (14), (26)-(29).

A :class:`JointController` sees only its own joint: a :class:`JointMeasurement`
(q_i, qd_i), a :class:`JointReference` (y_ir, yd_ir, ydd_ir) and its own adaptive
state z_i = [theta_if (L_f), theta_ig (L_g), theta_ip (L_p)]. With
e_i = [q_i - y_ir, qd_i - yd_ir]^T and s_i = e_i^T P_i B_i (P_i from eq. 30)::

    f_hat_i = theta_if^T xi_f(q_i, qd_i)                                   (10)
    g_hat_i = theta_ig^T xi_g(q_i)                                         (11)
    p_hat_i = theta_ip^T xi_p(|s_i|)                                       (12)
    u_ia    = -B_i^T P_i e_i / r_i = -s_i / r_i                            (26)
    u_i     = [-sgn(s_i) p_hat_i - f_hat_i - K_i^T e_i + ydd_ir + u_ia] / g_hat_i   (14)
    thetad_if = eta_f s_i xi_f(q_i, qd_i)                                  (27)
    thetad_ig = eta_g s_i xi_g(q_i) u_i                                    (28)
    thetad_ip = eta_p |s_i| xi_p(|s_i|)                                    (29)

Exact semantics: sgn(0) = 0 (sgn(x) = 1 for x > 0, -1 for x < 0); eq. (14) divides
by g_hat_i as is (a zero or negative g_hat_i is not caught here: the
simulator's divergence check stops the run); no saturation of u_i. The named
deviations of :class:`~modarm.control.params.RobustModification` change these
laws only when switched on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from modarm.control.params import ControllerParams


class JointMeasurement(NamedTuple):
    """What joint i measures: q_i [rad], qd_i [rad/s]."""

    q: float
    qd: float


class JointReference(NamedTuple):
    """Joint i's reference: y_ir [rad], yd_ir [rad/s], ydd_ir [rad/s^2]."""

    y: float
    yd: float
    ydd: float


class JointOutput(NamedTuple):
    """Result of one evaluation of the joint law.

    Attributes:
        u: u_i, the joint torque [N.m] (eq. 14).
        zdot: d z_i / dt, shape (L_f + L_g + L_p,) (eq. 27-29).
        s: s_i = e_i^T P_i B_i. f_hat, g_hat, p_hat: the fuzzy systems' outputs.
    """

    u: float
    zdot: np.ndarray
    s: float
    f_hat: float
    g_hat: float
    p_hat: float


def sgn(x: float) -> float:
    """sgn(x) with sgn(0) = 0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@dataclass(frozen=True, eq=False)
class JointController:
    """Controller of one joint (subsystem S_i of eq. 5).

    Args:
        params: controller parameters (the paper's by default).
    """

    params: ControllerParams = ControllerParams()

    def __post_init__(self) -> None:
        bf, bg, bp = self.params.fuzzy.bases()
        object.__setattr__(self, "basis_f", bf)
        object.__setattr__(self, "basis_g", bg)
        object.__setattr__(self, "basis_p", bp)
        lf, lg, lp = bf.size, bg.size, bp.size
        object.__setattr__(self, "slice_f", slice(0, lf))
        object.__setattr__(self, "slice_g", slice(lf, lf + lg))
        object.__setattr__(self, "slice_p", slice(lf + lg, lf + lg + lp))
        object.__setattr__(self, "_sets_q", bf.sets[0])
        object.__setattr__(self, "_sets_qd", bf.sets[1])
        object.__setattr__(self, "_sets_s", bp.sets[0])
        object.__setattr__(self, "_p12", self.params.s_gains[0])
        object.__setattr__(self, "_p22", self.params.s_gains[1])

    @property
    def state_size(self) -> int:
        """Length of z_i = L_f + L_g + L_p (21 for the paper's PAIRED rules)."""
        return self.slice_p.stop

    def initial_state(self) -> np.ndarray:
        """z_i(0): every theta equal to ``params.theta0`` (ones in the paper)."""
        return np.full(self.state_size, self.params.theta0)

    def sliding_variable(self, meas: JointMeasurement, ref: JointReference) -> float:
        """s_i = e_i^T P_i B_i = p12 (q_i - y_ir) + p22 (qd_i - yd_ir)."""
        return self._p12 * (meas.q - ref.y) + self._p22 * (meas.qd - ref.yd)

    def fuzzy_outputs(self, meas: JointMeasurement, z: np.ndarray) -> tuple[float, float]:
        """(f_hat_i, g_hat_i) at the measurement for adaptive state z_i (eq. 10-11)."""
        return (
            float(z[self.slice_f] @ self.basis_f.xi(meas.q, meas.qd)),
            float(z[self.slice_g] @ self.basis_g.xi(meas.q)),
        )

    def evaluate(self, meas: JointMeasurement, ref: JointReference, z: np.ndarray) -> JointOutput:
        """Torque u_i and adaptation rate dz_i/dt, eq. (14), (26)-(29).

        Args:
            meas: this joint's measurement.
            ref: this joint's reference.
            z: this joint's adaptive state, shape (state_size,).
        """
        prm = self.params
        rob = prm.robust
        e0 = meas.q - ref.y
        e1 = meas.qd - ref.yd
        s = self._p12 * e0 + self._p22 * e1
        abs_s = abs(s)
        # the q grades are shared by xi_f and xi_g (same sets); fall back to the
        # log-domain evaluation of xi_list if a Gaussian product underflows
        mu_q = self._sets_q.grades_list(meas.q)
        bf, bg, bp = self.basis_f, self.basis_g, self.basis_p
        xi_f = bf.xi_from_grades(mu_q, self._sets_qd.grades_list(meas.qd))
        if xi_f is None:
            xi_f = bf.xi_list(meas.q, meas.qd)
        xi_g = bg.xi_from_grades(mu_q)
        if xi_g is None:
            xi_g = bg.xi_list(meas.q)
        xi_p = bp.xi_from_grades(self._sets_s.grades_list(abs_s))
        if xi_p is None:
            xi_p = bp.xi_list(abs_s)
        zl = z.tolist()
        th_f = zl[self.slice_f]
        th_g = zl[self.slice_g]
        th_p = zl[self.slice_p]
        f_hat = sum([a * b for a, b in zip(th_f, xi_f, strict=True)])  # (10)
        g_hat = sum([a * b for a, b in zip(th_g, xi_g, strict=True)])  # (11)
        p_hat = sum([a * b for a, b in zip(th_p, xi_p, strict=True)])  # (12)
        u_a = -s / prm.r  # (26)
        g_div = g_hat if rob.g_min is None else max(g_hat, rob.g_min)
        # (14)
        u = (-sgn(s) * p_hat - f_hat - (prm.k[0] * e0 + prm.k[1] * e1) + ref.ydd + u_a) / g_div
        cf = prm.eta_f * s
        dz = [cf * v for v in xi_f]  # (27)
        cg = prm.eta_g * s * u
        dg = [cg * v for v in xi_g]  # (28)
        if rob.g_min is not None and g_hat <= rob.g_min:
            rate = sum([a * b for a, b in zip(xi_g, dg, strict=True)])
            if rate < 0.0:  # projection keeping g_hat >= g_min
                k = rate / sum([v * v for v in xi_g])
                dg = [a - k * b for a, b in zip(dg, xi_g, strict=True)]
        dz += dg
        cp = prm.eta_p * abs_s if abs_s > rob.dead_zone else 0.0
        if rob.sigma > 0.0:  # (29)
            cs = prm.eta_p * rob.sigma
            dz += [cp * a - cs * b for a, b in zip(xi_p, th_p, strict=True)]
        else:
            dz += [cp * v for v in xi_p]
        zdot = np.array(dz)
        return JointOutput(u, zdot, s, f_hat, g_hat, p_hat)
