"""Eq. (30): the Riccati-like equation, checked against its residual and closed forms."""

import numpy as np
import pytest
import scipy.linalg as sla

from modarm.control import ControllerParams, riccati_residual, solve_riccati_like
from modarm.control.riccati import closed_loop_matrix
from modarm.errors import ControllerConfigError

Q = np.diag([10.0, 10.0])


def test_paper_parameters_reduce_to_lyapunov_closed_form():
    """r = 2 rho^2: Lambda^T P + P Lambda + Q = 0; for K = [4, 10], Q = 10 I the solution is
    P = [[15, 1.25], [1.25, 0.625]] (solve the three linear equations by hand)."""
    p = solve_riccati_like([4.0, 10.0], Q, 2 * 0.05**2, 0.05)
    np.testing.assert_allclose(p, [[15.0, 1.25], [1.25, 0.625]], atol=1e-12)
    assert np.abs(riccati_residual(p, [4, 10], Q, 2 * 0.05**2, 0.05)).max() < 1e-12


@pytest.mark.parametrize("r,rho", [(0.004, 0.05), (0.001, 0.05), (0.5, 1.0), (1e-4, 0.3)])
def test_general_r_satisfies_equation_30(r, rho):
    k = [4.0, 10.0]
    p = solve_riccati_like(k, Q, r, rho)
    res = riccati_residual(p, k, Q, r, rho)
    assert np.abs(res).max() < 1e-9 * max(1.0, np.abs(p).max())
    assert np.allclose(p, p.T) and np.linalg.eigvalsh(p).min() > 0
    # the stabilising solution: Lambda - c B B^T P is Hurwitz
    c = 2 / r - 1 / rho**2
    acl = closed_loop_matrix(k) - c * np.array([[0.0], [1.0]]) @ np.array([[0.0, 1.0]]) @ p
    assert np.linalg.eigvals(acl).real.max() < 0


def test_riccati_is_continuous_at_the_lyapunov_limit():
    rho = 0.05
    p0 = solve_riccati_like([4, 10], Q, 2 * rho**2, rho)
    p1 = solve_riccati_like([4, 10], Q, 2 * rho**2 * (1 - 1e-7), rho)
    np.testing.assert_allclose(p1, p0, rtol=1e-5)


def test_r_above_two_rho_squared_is_rejected():
    with pytest.raises(ControllerConfigError, match="r_i = 0.006 > 2 rho"):
        solve_riccati_like([4, 10], Q, 0.006, 0.05)
    with pytest.raises(ControllerConfigError):
        ControllerParams(r=0.006)


def test_bad_gains_and_q_rejected():
    with pytest.raises(ControllerConfigError, match="K_i"):
        solve_riccati_like([-4, 10], Q, 0.005, 0.05)
    with pytest.raises(ControllerConfigError, match="Q_i"):
        solve_riccati_like([4, 10], [[1, 2], [2, 1]], 0.005, 0.05)


def test_fair_gains_are_k_plus_btp_over_r():
    prm = ControllerParams()
    kp, kd = prm.fair_gains()
    assert kp == pytest.approx(4 + 1.25 / 0.005) and kd == pytest.approx(10 + 0.625 / 0.005)
    assert (round(kp), round(kd)) == (254, 135)


def test_lyapunov_solution_matches_scipy_directly():
    lam = closed_loop_matrix([3.0, 7.0])
    q = np.array([[4.0, 1.0], [1.0, 2.0]])
    p = solve_riccati_like([3.0, 7.0], q, 2 * 0.2**2, 0.2)
    np.testing.assert_allclose(p, sla.solve_continuous_lyapunov(lam.T, -q), atol=1e-12)
