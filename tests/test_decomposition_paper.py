"""The split of eq. (2)-(3) on the paper's configurations a and b (section IV) equals the
hand split of the paper's closed-form matrices, within 1e-3 (the paper rounds to 4 digits).
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.decomposition import Decomposition, LocalSplit
from modarm.util.paths import ASSEMBLIES_DIR

TOL = 1e-3  # the paper prints 4 significant digits (0.6066 for 0.60667)


def _paper_a(q, qd):
    q1, q2 = q[..., 0], q[..., 1]
    c2, s2 = np.cos(q2), np.sin(q2)
    m = np.array([[0.36 * c2 + 0.6066, 0.18 * c2 + 0.1233], [0.18 * c2 + 0.1233, 0.1233 + 0 * c2]])
    c = np.array(
        [
            [-0.36 * s2 * qd[..., 1], -0.18 * s2 * qd[..., 1]],
            [0.18 * s2 * (qd[..., 0] - qd[..., 1]), 0.18 * s2 * qd[..., 0]],
        ]
    )
    g = np.array([-5.88 * np.sin(q1 + q2) - 17.64 * np.sin(q1), -5.88 * np.sin(q1 + q2)])
    return m, c, g


def _paper_b(q, qd):
    q1, q2 = q[..., 0], q[..., 1]
    c2, s2 = np.cos(q2), np.sin(q2)
    m = np.array([[0.17 - 0.1166 * c2**2, -0.06 * c2], [-0.06 * c2, 0.1233 + 0 * c2]])
    c = np.array(
        [
            [0.1166 * np.sin(2 * q2) * qd[..., 1], 0.06 * s2 * qd[..., 1]],
            [
                0.06 * s2 * qd[..., 1] - 0.0583 * np.sin(2 * q2) * qd[..., 0],
                -0.06 * s2 * qd[..., 0],
            ],
        ]
    )
    g = np.array([-5.88 * np.cos(q1) * s2 + 3.92 * np.sin(q1), -5.88 * np.sin(q1) * c2])
    return m, c, g


# hand split by a reader of eq. (3): local M_i, C_i (zero here) and G_i(q_i)
HAND = {
    "paper_a": (_paper_a, (0.6066, 0.1233), lambda q1: (-17.64 * np.sin(q1), 0.0 * q1)),
    "paper_b": (_paper_b, (0.17 - 0.0583, 0.1233), lambda q1: (3.92 * np.sin(q1), 0.0 * q1)),
}


@pytest.fixture(scope="module", params=sorted(HAND))
def paper(request):
    robot = load_robot(ASSEMBLIES_DIR / f"{request.param}.yaml")
    return request.param, Decomposition.from_plant(robot.plant)


def _states(seed, count=200):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(-np.pi, np.pi, (count, 2)),
        rng.uniform(-2, 2, (count, 2)),
        rng.uniform(-5, 5, (count, 2)),
    )


def test_local_terms_equal_hand_split(paper):
    name, dec = paper
    _, masses, gravity = HAND[name]
    q, qd, _ = _states(0)
    m_loc = dec.local.mass_local(q)
    np.testing.assert_allclose(m_loc, np.broadcast_to(masses, q.shape), atol=TOL)
    np.testing.assert_allclose(dec.local.coriolis_factor(q), 0.0, atol=TOL)
    g1, g2 = gravity(q[:, 0])
    np.testing.assert_allclose(dec.local.gravity_local(q)[:, 0], g1, atol=TOL)
    # G_2 local is the mean of -5.88 sin(q1 + q2) (a) or -5.88 sin q1 cos q2 (b): zero
    np.testing.assert_allclose(dec.local.gravity_local(q)[:, 1], g2, atol=TOL)


def test_interconnection_equals_hand_eq3(paper):
    """Z_i from eq. (3) with the paper's matrices and the hand-split local terms."""
    name, dec = paper
    closed, masses, gravity = HAND[name]
    q, qd, qdd = _states(1)
    z = dec.interconnection(q, qd, qdd)
    for b in range(q.shape[0]):
        m, c, g = closed(q[b], qd[b])
        g_loc = np.array(gravity(q[b, 0]))
        z_hand = m @ qdd[b] + c @ qd[b] + g - (np.array(masses) * qdd[b] + g_loc)
        np.testing.assert_allclose(z[b], z_hand, atol=TOL * 10, rtol=0)
        np.testing.assert_allclose(
            dec.interconnection_eq3(q[b], qd[b], qdd[b]), z_hand, atol=TOL * 10, rtol=0
        )


def test_config_a_z1_contains_the_cos_q2_inertia_term():
    """For configuration a, Z_1 at qd = 0, qdd = e_1 is 0.36 cos q2 (- 5.88 sin(q1 + q2))."""
    dec = Decomposition.from_plant(load_robot(ASSEMBLIES_DIR / "paper_a.yaml").plant)
    q2 = np.linspace(-np.pi, np.pi, 25)
    q = np.column_stack([np.zeros_like(q2), q2])
    z = dec.interconnection(q, np.zeros_like(q), np.column_stack([np.ones_like(q2), 0 * q2]))
    np.testing.assert_allclose(z[:, 0], 0.36 * np.cos(q2) - 5.88 * np.sin(q2), atol=TOL)


def test_frozen_split_at_zero_for_config_a():
    """Frozen at q = 0: M_1 = 0.36 + 0.6066, G_1 = -23.52 sin q1, G_2 = -5.88 sin q2."""
    dec = Decomposition.from_plant(
        load_robot(ASSEMBLIES_DIR / "paper_a.yaml").plant, LocalSplit.FROZEN, nominal=[0.0, 0.0]
    )
    q1 = np.linspace(-np.pi, np.pi, 25)
    q = np.column_stack([q1, q1[::-1] + 0.3])
    np.testing.assert_allclose(dec.local.mass_local(q)[:, 0], 0.9666, atol=TOL)
    np.testing.assert_allclose(dec.local.gravity_local(q)[:, 0], -23.52 * np.sin(q1), atol=TOL)
    np.testing.assert_allclose(dec.local.gravity_local(q)[:, 1], -5.88 * np.sin(q[:, 1]), atol=TOL)
