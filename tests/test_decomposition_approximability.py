"""Fuzzy approximability (eq. 16-19): theta* and w_i1 against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.decomposition import (
    Decomposition,
    FitMethod,
    fit_decomposition,
    fit_subsystem,
    pointwise,
)
from modarm.errors import DimensionError
from modarm.fuzzy import FuzzyBasis, RuleBase, default_q_sets, default_qd_sets
from modarm.util.paths import ASSEMBLIES_DIR


@pytest.fixture(scope="module")
def paper_a():
    return Decomposition.from_plant(load_robot(ASSEMBLIES_DIR / "paper_a.yaml").plant)


def _samples(seed, count=300, n=2):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-3, 3, (count, n)),
        rng.uniform(-6, 6, (count, n)),
        rng.uniform(-10, 10, (count, n)),
    )


def _trig(x):
    q = x[:, 0]
    return np.column_stack([np.ones_like(q), np.sin(q), np.cos(q)])


def test_exactly_representable_subsystem(paper_a):
    """Config a, joint 1: f_1 = 17.64 sin q1 / M_1, g_1 = 1 / M_1 lie in span{1, sin, cos}:
    theta* is the closed form and w_11 vanishes."""
    q, qd, u = _samples(0)
    sub = paper_a.subsystems[0]
    m1 = float(sub.mass(0.0))
    for method in FitMethod:
        fit = fit_subsystem(sub, _trig, _trig, q[:, 0], qd[:, 0], u[:, 0], method=method)
        np.testing.assert_allclose(fit.theta_f, [0.0, 17.64 / m1, 0.0], atol=1e-6)
        np.testing.assert_allclose(fit.theta_g, [1.0 / m1, 0.0, 0.0], atol=1e-6)
        assert fit.w1_max < 1e-5
    assert m1 == pytest.approx(0.6066, abs=1e-3)


@pytest.mark.parametrize("rules", [RuleBase.PAIRED, RuleBase.GRID])
def test_fuzzy_basis_fit(paper_a, rules):
    """With the controller's fuzzy basis: w_i1 = f-error + g-error u (eq. 19), the minimax
    sup error (eq. 16) is never above the least-squares one, and the batched and pointwise
    bases agree."""
    xi_f = FuzzyBasis((default_q_sets(), default_qd_sets()), rules)
    xi_g = FuzzyBasis((default_q_sets(),))
    q, qd, u = _samples(1)
    ls = fit_decomposition(paper_a, xi_f.xi_batch, xi_g.xi_batch, q, qd, u)
    mm = fit_decomposition(
        paper_a, xi_f.xi_batch, xi_g.xi_batch, q, qd, u, method=FitMethod.MINIMAX
    )
    for i, (a, b) in enumerate(zip(ls, mm, strict=True)):
        sub = paper_a.subsystems[i]
        xf = xi_f.xi_batch(np.column_stack([q[:, i], qd[:, i]]))
        xg = xi_g.xi_batch(q[:, i][:, None])
        np.testing.assert_allclose(a.g_error, sub.g(q[:, i]) - xg @ a.theta_g, atol=1e-12)
        np.testing.assert_allclose(a.f_error, sub.f(q[:, i], qd[:, i]) - xf @ a.theta_f, atol=1e-12)
        np.testing.assert_allclose(a.w1, a.f_error + a.g_error * u[:, i], atol=1e-12)
        np.testing.assert_allclose(b.w1, b.f_error + b.g_error * u[:, i], atol=1e-12)
        # g_i = 1 / M_i is constant and the normalised basis is a partition of unity
        assert a.g_error_max < 1e-9
        assert b.f_error_max <= a.f_error_max * (1 + 1e-7) + 1e-9
        assert b.g_error_max <= a.g_error_max * (1 + 1e-7) + 1e-9
        # least squares minimises the sum of squares: below the minimax fit's
        assert np.sum(a.f_error**2) <= np.sum(b.f_error**2) * (1 + 1e-9) + 1e-12
    pw = fit_subsystem(
        paper_a.subsystems[0],
        pointwise(lambda x: xi_f.xi(*x)),
        pointwise(lambda x: xi_g.xi(*x)),
        q[:, 0],
        qd[:, 0],
        u[:, 0],
    )
    np.testing.assert_allclose(pw.theta_f, ls[0].theta_f, atol=1e-9)


def test_theta_bound_is_respected(paper_a):
    xi_g = FuzzyBasis((default_q_sets(),))
    q, qd, u = _samples(2)
    fit = fit_subsystem(
        paper_a.subsystems[0],
        _trig,
        xi_g.xi_batch,
        q[:, 0],
        qd[:, 0],
        u[:, 0],
        method=FitMethod.MINIMAX,
        theta_bound=5.0,
    )
    assert np.abs(fit.theta_f).max() <= 5.0 + 1e-9  # 17.64 / M_1 = 29 is out of reach
    assert fit.f_error_max > 1.0


def test_bad_basis_shape(paper_a):
    q, qd, u = _samples(3)
    with pytest.raises(DimensionError):
        fit_subsystem(paper_a.subsystems[0], lambda x: x[:5], _trig, q[:, 0], qd[:, 0], u[:, 0])


def test_minimax_on_a_small_visited_region(paper_a):
    """Samples in a corner of the basis' range (most of the 49 GRID rules barely fire): the
    minimax LP still solves and is not worse than least squares in the sup norm."""
    xi_f = FuzzyBasis((default_q_sets(), default_qd_sets()), RuleBase.GRID)
    xi_g = FuzzyBasis((default_q_sets(),))
    rng = np.random.default_rng(4)
    q = rng.uniform(-0.3, 2.0, 1500)
    qd = rng.uniform(-3.0, 1.0, 1500)
    u = rng.uniform(-10, 10, 1500)
    sub = paper_a.subsystems[0]
    ls = fit_subsystem(sub, xi_f.xi_batch, xi_g.xi_batch, q, qd, u)
    mm = fit_subsystem(sub, xi_f.xi_batch, xi_g.xi_batch, q, qd, u, method=FitMethod.MINIMAX)
    assert mm.f_error_max <= ls.f_error_max * (1 + 1e-7) + 1e-9
    assert mm.f_error_max < 1e-2  # 49 rules represent 29 sin q1 well on this region
