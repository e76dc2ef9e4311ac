"""Assumption 2 (eq. 13): the LP estimate of d_ij against closed-form optima."""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.decomposition import (
    BoundObjective,
    Decomposition,
    assumption2_weights,
    estimate_interconnection_bound,
    filtered_error,
    interconnection_bound_along,
)
from modarm.errors import DimensionError
from modarm.util.paths import ASSEMBLIES_DIR

TOL = 1e-7  # HiGHS feasibility tolerance is 1e-7


def test_weights():
    s = np.array([-2.0, 0.0, 0.5])
    np.testing.assert_allclose(assumption2_weights(s), [7.0, 1.0, 1.75])


def test_constant_weights_give_row_sum_equal_to_sup():
    """s = 0 => E_j = 1 and the minimal row sum is max_t |h_i(t)| (SUM), or that over n for
    the minimal row maximum (MAX, spread evenly)."""
    rng = np.random.default_rng(0)
    h = rng.normal(size=(300, 3)) * [1.0, 5.0, 0.1]
    s = np.zeros_like(h)
    sup = np.abs(h).max(axis=0)
    b = estimate_interconnection_bound(h, s)
    np.testing.assert_allclose(b.d.sum(axis=1), sup, rtol=TOL)
    m = estimate_interconnection_bound(h, s, objective=BoundObjective.MAX)
    np.testing.assert_allclose(m.d.max(axis=1), sup / 3, rtol=TOL)
    assert m.strength == pytest.approx(sup.max() / 3, rel=TOL)


def test_single_joint_recovers_planted_coefficient():
    """n = 1 and h = 2.5 E(s) sign-flipped: the only optimum is d = 2.5."""
    rng = np.random.default_rng(1)
    s = rng.normal(size=(200, 1))
    h = 2.5 * assumption2_weights(s) * np.sign(rng.normal(size=(200, 1)))
    b = estimate_interconnection_bound(h, s)
    assert b.d[0, 0] == pytest.approx(2.5, rel=TOL)


def test_planted_bound_is_feasible_and_not_beaten():
    """With h_i = sum_j D_ij E_j, D itself is feasible: the LP optimum is feasible and has a
    row sum <= that of D; the bound holds at every sample."""
    rng = np.random.default_rng(2)
    d_true = rng.uniform(0, 1, (4, 4))
    s = rng.normal(size=(500, 4))
    h = assumption2_weights(s) @ d_true.T * rng.uniform(0.2, 1.0, (500, 4))
    b = estimate_interconnection_bound(h, s)
    assert np.all(b.d.sum(axis=1) <= d_true.sum(axis=1) * (1 + TOL))
    assert np.all(np.abs(h) <= b.bound(s) * (1 + TOL) + TOL)
    np.testing.assert_allclose(b.p(s), 4 * b.strength * assumption2_weights(s))


def test_filtered_error():
    p = np.array([[3.0, 0.5], [0.5, 2.0]])
    e0 = np.array([[1.0, -2.0]])
    e1 = np.array([[0.1, 0.3]])
    np.testing.assert_allclose(filtered_error(e0, e1, p), [[0.5 + 0.2, -1.0 + 0.6]])


def test_shape_errors():
    with pytest.raises(DimensionError):
        estimate_interconnection_bound(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(DimensionError):
        filtered_error(np.zeros((2, 2)), np.zeros((2, 2)), np.eye(3))


def test_along_paper_a_reference():
    """h along the paper's configuration-a reference (ideal tracking, s = 0): the bound holds
    and the row sums are the sup of |h_i| along the run."""
    dec = Decomposition.from_plant(load_robot(ASSEMBLIES_DIR / "paper_a.yaml").plant)
    t = np.linspace(0.0, 2 * np.pi, 400)
    q = np.column_stack(
        [0.5 * np.cos(t) + 0.2 * np.sin(3 * t), 0.3 * np.cos(3 * t) - 0.5 * np.sin(2 * t)]
    )
    qd = np.column_stack(
        [-0.5 * np.sin(t) + 0.6 * np.cos(3 * t), -0.9 * np.sin(3 * t) - 1.0 * np.cos(2 * t)]
    )
    qdd = np.column_stack(
        [-0.5 * np.cos(t) - 1.8 * np.sin(3 * t), -2.7 * np.cos(3 * t) + 2.0 * np.sin(2 * t)]
    )
    s = np.zeros_like(q)
    b = interconnection_bound_along(dec, q, qd, qdd, s)
    h = dec.h(q, qd, qdd)
    np.testing.assert_allclose(b.d.sum(axis=1), np.abs(h).max(axis=0), rtol=TOL)
    assert b.joint_names == ("j1_joint", "j2_joint")
