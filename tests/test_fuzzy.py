"""Fuzzy basis (eq. 10-12): normalisation, closed forms, rule bases, membership kinds."""

import math

import numpy as np
import pytest

from modarm.errors import ControllerConfigError, DimensionError
from modarm.fuzzy import (
    FuzzyBasis,
    MembershipKind,
    MembershipSets,
    RuleBase,
    default_q_sets,
    default_qd_sets,
    default_s_sets,
)

RNG = np.random.default_rng(20260413)


def test_defaults_have_seven_sets_per_input():
    for sets in (default_q_sets(), default_qd_sets(), default_s_sets()):
        assert sets.count == 7
    assert default_q_sets().centres.tolist() == [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]


@pytest.mark.parametrize("kind", list(MembershipKind))
@pytest.mark.parametrize("rules", list(RuleBase))
def test_xi_is_a_partition_of_unity(kind, rules):
    basis = FuzzyBasis((default_q_sets(kind), default_qd_sets(kind)), rules)
    assert basis.size == (7 if rules is RuleBase.PAIRED else 49)
    # inside the grid every point fires a rule for both kinds when PAIRED sets align
    for q, qd in RNG.uniform([-4, -8], [4, 8], size=(200, 2)):
        xi = basis.xi(q, qd)
        assert xi.shape == (basis.size,)
        assert np.all(xi >= 0.0)
        total = xi.sum()
        assert total == pytest.approx(1.0, abs=1e-12) or total == 0.0
        if kind is MembershipKind.GAUSSIAN or rules is RuleBase.GRID:
            assert total == pytest.approx(1.0, abs=1e-12)
        # ones as consequents output exactly the normalisation
        assert basis.output(np.ones(basis.size), q, qd) == pytest.approx(total, abs=1e-12)


def test_gaussian_paired_closed_form():
    """xi_l = exp(-(q-c_l)^2/2 - (qd-d_l)^2/8) / sum (widths 1 and 2)."""
    basis = FuzzyBasis((default_q_sets(), default_qd_sets()), RuleBase.PAIRED)
    q, qd = 0.37, -1.9
    c = np.arange(-3.0, 4.0)
    d = 2.0 * c
    w = np.exp(-0.5 * (q - c) ** 2 - 0.5 * ((qd - d) / 2.0) ** 2)
    np.testing.assert_allclose(basis.xi(q, qd), w / w.sum(), rtol=0, atol=1e-15)


def test_grid_is_outer_product_of_single_input_bases():
    """With product inference the GRID basis factorises: xi(q, qd) = xi(q) (x) xi(qd)."""
    qs, qds = default_q_sets(), default_qd_sets()
    grid = FuzzyBasis((qs, qds), RuleBase.GRID)
    bq, bqd = FuzzyBasis((qs,)), FuzzyBasis((qds,))
    for q, qd in RNG.uniform(-5, 5, size=(50, 2)):
        np.testing.assert_allclose(
            grid.xi(q, qd), np.outer(bq.xi(q), bqd.xi(qd)).ravel(), atol=1e-15
        )


def test_triangular_interpolates_linearly_between_centres():
    """Triangles of half-base = spacing form a linear interpolation: theta^T xi(x) is the
    piecewise-linear interpolant of theta at the centres; shoulders hold the end values."""
    sets = MembershipSets.uniform(-3, 3, 7, kind=MembershipKind.TRIANGULAR)
    basis = FuzzyBasis((sets,))
    theta = RNG.normal(size=7)
    for x in RNG.uniform(-5, 5, size=100):
        assert basis.output(theta, x) == pytest.approx(np.interp(x, sets.centres, theta), abs=1e-12)


def test_triangular_paired_can_fire_no_rule():
    tri = MembershipKind.TRIANGULAR
    basis = FuzzyBasis((default_q_sets(tri), default_qd_sets(tri)), RuleBase.PAIRED)
    # q at centre 1 (-2 rad), qd at centre 5 (4 rad/s): no paired rule fires -> xi = 0
    np.testing.assert_array_equal(basis.xi(-2.0, 4.0), np.zeros(7))


def test_gaussian_far_outside_uses_log_domain_and_nearest_rule():
    basis = FuzzyBasis((default_s_sets(),))
    xi = basis.xi(1e4)
    assert np.all(np.isfinite(xi))
    assert xi[-1] == pytest.approx(1.0)
    # underflow fallback agrees with the direct formula where both are defined
    x = 20.0
    c = np.linspace(0, 3, 7)
    la = -0.5 * ((x - c) / 0.5) ** 2
    ref = np.exp(la - la.max()) / np.exp(la - la.max()).sum()
    np.testing.assert_allclose(basis.xi(x), ref, atol=1e-12)
    assert math.isclose(basis.xi(x).sum(), 1.0)


def test_xi_batch_matches_pointwise():
    basis = FuzzyBasis((default_q_sets(), default_qd_sets()), RuleBase.GRID)
    pts = RNG.uniform(-3, 3, size=(10, 2))
    np.testing.assert_array_equal(basis.xi_batch(pts), np.array([basis.xi(*p) for p in pts]))


def test_bad_configuration_raises():
    with pytest.raises(ControllerConfigError, match="strictly increasing"):
        MembershipSets([0.0, 0.0, 1.0], 1.0)
    with pytest.raises(ControllerConfigError, match="widths must be > 0"):
        MembershipSets([0.0, 1.0], [1.0, 0.0])
    with pytest.raises(ControllerConfigError, match="GRID"):
        FuzzyBasis((MembershipSets.uniform(0, 1, 5), default_qd_sets()), RuleBase.PAIRED)
    with pytest.raises(ControllerConfigError, match="same membership kind"):
        FuzzyBasis((default_q_sets(), default_qd_sets(MembershipKind.TRIANGULAR)))
    with pytest.raises(DimensionError):
        FuzzyBasis((default_q_sets(),)).xi(1.0, 2.0)
