"""The Riccati-like equation (30) of the paper.

    Lambda_i^T P_i + P_i Lambda_i - P_i B_i (2/r_i - 1/rho^2) B_i^T P_i + Q_i = 0     (30)

with Lambda_i = A_i - B_i K_i^T, A_i = [[0, 1], [0, 0]], B_i = [0, 1]^T. Write
c = 2/r_i - 1/rho^2 for the quadratic coefficient. The theorem requires
r_i <= 2 rho^2, i.e. c >= 0:

* c = 0 (r_i = 2 rho^2, the paper's choice): (30) is the Lyapunov equation
  Lambda^T P + P Lambda + Q = 0, solved with ``scipy.linalg.solve_continuous_lyapunov``;
* c > 0: (30) is the algebraic Riccati equation with R = 1/c, solved with
  ``scipy.linalg.solve_continuous_are`` (stabilising solution);
* c < 0 (r_i > 2 rho^2) is rejected with :class:`ControllerConfigError`.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from modarm.errors import ControllerConfigError

A_I = np.array([[0.0, 1.0], [0.0, 0.0]])
"""A_i of eq. (5), shape (2, 2)."""
B_I = np.array([[0.0], [1.0]])
"""B_i of eq. (5), shape (2, 1)."""


def closed_loop_matrix(k: object) -> np.ndarray:
    """Lambda_i = A_i - B_i K_i^T of eq. (7), shape (2, 2), for K_i = [k1, k2]."""
    kk = np.asarray(k, dtype=float).reshape(2)
    return A_I - B_I @ kk[None, :]


def quadratic_coefficient(r: float, rho: float) -> float:
    """c = 2/r_i - 1/rho^2 of eq. (30)."""
    return 2.0 / r - 1.0 / rho**2


def solve_riccati_like(k: object, q: object, r: float, rho: float) -> np.ndarray:
    """Solve eq. (30) for P_i = P_i^T > 0.

    Args:
        k: gain vector K_i = [k1, k2] (both > 0 so that Lambda_i is Hurwitz).
        q: Q_i, symmetric positive definite, shape (2, 2).
        r: weighting factor r_i > 0 with r_i <= 2 rho^2.
        rho: attenuation level rho > 0.

    Returns:
        P_i, shape (2, 2), symmetric positive definite.

    Raises:
        ControllerConfigError: r_i > 2 rho^2, non-positive r_i / rho / gains, or Q_i
            not symmetric positive definite.
    """
    kk = np.asarray(k, dtype=float).reshape(-1)
    qq = np.asarray(q, dtype=float)
    if kk.shape != (2,) or np.any(kk <= 0.0):
        raise ControllerConfigError(f"K_i must be two positive gains [k1, k2], got {kk.tolist()}")
    if qq.shape != (2, 2) or not np.allclose(qq, qq.T) or np.linalg.eigvalsh(qq).min() <= 0:
        raise ControllerConfigError(
            f"Q_i must be symmetric positive definite 2x2, got {qq.tolist()}"
        )
    if not (r > 0.0 and rho > 0.0):
        raise ControllerConfigError(f"need r_i > 0 and rho > 0, got r_i = {r}, rho = {rho}")
    c = quadratic_coefficient(r, rho)
    # r == 2 rho^2 up to round-off counts as the Lyapunov case
    if c < -1e-12 / rho**2:
        raise ControllerConfigError(
            f"r_i = {r:g} > 2 rho^2 = {2 * rho**2:g}: eq. (30) needs r_i <= 2 rho^2 "
            "(the quadratic coefficient 2/r_i - 1/rho^2 would be negative)"
        )
    lam = closed_loop_matrix(kk)
    if c <= 1e-12 / rho**2:
        p = sla.solve_continuous_lyapunov(lam.T, -qq)
    else:
        p = sla.solve_continuous_are(lam, B_I, qq, np.array([[1.0 / c]]))
    p = 0.5 * (p + p.T)
    if np.linalg.eigvalsh(p).min() <= 0.0:
        raise ControllerConfigError(f"eq. (30) has no positive definite solution: P = {p.tolist()}")
    return p


def riccati_residual(p: object, k: object, q: object, r: float, rho: float) -> np.ndarray:
    """Left-hand side of eq. (30) at P (zero for the solution), shape (2, 2)."""
    pp = np.asarray(p, dtype=float)
    lam = closed_loop_matrix(k)
    c = quadratic_coefficient(r, rho)
    return lam.T @ pp + pp @ lam - c * (pp @ B_I @ B_I.T @ pp) + np.asarray(q, dtype=float)
