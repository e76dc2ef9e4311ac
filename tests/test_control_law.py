"""The per-joint law (eq. 14, 26-29), decentralisation, named deviations, baselines."""

import sys
from pathlib import Path

import numpy as np
import pytest

from modarm.control import (
    ComputedTorqueController,
    ControllerParams,
    DecentralizedController,
    GainSet,
    JointController,
    JointMeasurement,
    JointReference,
    PDController,
    RobustModification,
    baseline_gains,
    sgn,
)
from modarm.control.trajectories import SumOfSines, default_reference, paper_reference_a
from modarm.plant.plant import Plant

RNG = np.random.default_rng(7)
UR5_URDF = (
    Path(sys.prefix)
    / "lib"
    / f"python{sys.version_info.major}.{sys.version_info.minor}"
    / "site-packages/cmeel.prefix/share/example-robot-data/robots"
    / "ur_description/urdf/ur5_robot.urdf"
)


@pytest.fixture(scope="module")
def ur5_plant():
    return Plant.from_urdf(UR5_URDF, gravity=(0, 0, -9.81))


def _random_z(ctrl, scale=0.5):
    return ctrl.initial_state() + scale * RNG.normal(size=ctrl.state_size)


def test_joint_law_matches_equations_written_out():
    """Eq. (14), (26)-(29) recomputed with numpy from the bases and P."""
    jc = JointController()
    prm = jc.params
    p = prm.p
    for _ in range(20):
        q, qd, y, yd, ydd = RNG.normal(size=5)
        z = 1.0 + 0.3 * RNG.normal(size=jc.state_size)
        out = jc.evaluate(JointMeasurement(q, qd), JointReference(y, yd, ydd), z)
        e = np.array([q - y, qd - yd])
        s = float(e @ p @ np.array([0.0, 1.0]))
        xf, xg, xp = jc.basis_f.xi(q, qd), jc.basis_g.xi(q), jc.basis_p.xi(abs(s))
        tf, tg, tp = z[:7], z[7:14], z[14:21]
        g_hat = tg @ xg
        u = (-np.sign(s) * (tp @ xp) - tf @ xf - np.dot(prm.k, e) + ydd - s / prm.r) / g_hat
        assert out.s == pytest.approx(s, rel=1e-13)
        assert out.u == pytest.approx(u, rel=1e-11)
        np.testing.assert_allclose(out.zdot[:7], prm.eta_f * s * xf, rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(out.zdot[7:14], prm.eta_g * s * xg * out.u, rtol=1e-12)
        np.testing.assert_allclose(out.zdot[14:], prm.eta_p * abs(s) * xp, rtol=1e-12)


def test_paper_initial_torque_closed_form():
    """All thetas = 1 (normalised basis: f_hat = g_hat = p_hat = 1) at q = [2, 2], qd = 0:
    u_i = -sgn(s_i) - 1 - K^T e_i + ydd_i - s_i / r with s_i = 1.25 e_i0 + 0.625 ed_i0."""
    ref = paper_reference_a()
    ctrl = DecentralizedController(ref)
    q, qd = np.array([2.0, 2.0]), np.zeros(2)
    tau, _ = ctrl.evaluate(0.0, q, qd, ctrl.initial_state())
    y, yd, ydd = ref.evaluate(0.0)
    e0, e1 = q - y, qd - yd
    s = 1.25 * e0 + 0.625 * e1
    expect = -np.sign(s) - 1.0 - (4 * e0 + 10 * e1) + ydd - s / 0.005
    np.testing.assert_allclose(tau, expect, rtol=1e-12)


def test_sgn_of_zero_is_zero():
    assert (sgn(0.0), sgn(-0.0), sgn(2.0), sgn(-1e-300)) == (0.0, 0.0, 1.0, -1.0)
    jc = JointController()
    out = jc.evaluate(JointMeasurement(0.3, 0.1), JointReference(0.3, 0.1, 0.0), jc.initial_state())
    assert out.s == 0.0
    assert out.u == pytest.approx(-1.0)  # -f_hat only, no switching term
    np.testing.assert_array_equal(out.zdot, np.zeros(jc.state_size))


def test_decentralisation_other_joints_do_not_matter():
    """Changing every other joint's q, qd, z leaves joint i's torque and rate unchanged."""
    ref = default_reference(-np.pi * np.ones(5), np.pi * np.ones(5))
    ctrl = DecentralizedController(ref)
    q, qd, z = RNG.normal(size=5), RNG.normal(size=5), _random_z(ctrl)
    tau, zdot = ctrl.evaluate(0.7, q, qd, z)
    for i in range(5):
        others = np.arange(5) != i
        q2, qd2, z2 = q.copy(), qd.copy(), z.copy()
        q2[others] += RNG.normal(size=4)
        qd2[others] += RNG.normal(size=4)
        mask = np.ones(ctrl.state_size, bool)
        mask[ctrl.joint_slice(i)] = False
        z2[mask] += RNG.normal(size=mask.sum())
        tau2, zdot2 = ctrl.evaluate(0.7, q2, qd2, z2)
        assert tau2[i] == tau[i]
        np.testing.assert_array_equal(zdot2[ctrl.joint_slice(i)], zdot[ctrl.joint_slice(i)])
        # and joint i's own state does matter (the test can fail)
        q3 = q.copy()
        q3[i] += 0.1
        assert ctrl.evaluate(0.7, q3, qd, z)[0][i] != tau[i]


def test_every_joint_uses_the_same_law():
    ref = default_reference(-np.ones(3), np.ones(3))
    ctrl = DecentralizedController(ref)
    assert len({id(j) for j in ctrl.joints}) == 1 or all(
        j.params == ctrl.joints[0].params for j in ctrl.joints
    )
    assert ctrl.state_size == 3 * 21


def test_g_min_projection_keeps_g_hat_from_decreasing():
    rob = RobustModification(g_min=0.5)
    jc = JointController(ControllerParams(robust=rob))
    z = jc.initial_state()
    z[jc.slice_g] = 0.4  # g_hat = 0.4 < g_min
    meas, ref = JointMeasurement(0.2, 0.0), JointReference(0.0, 0.0, 0.0)
    out = jc.evaluate(meas, ref, z)
    xg = jc.basis_g.xi(0.2)
    assert out.g_hat == pytest.approx(0.4)
    assert xg @ out.zdot[jc.slice_g] >= -1e-15  # g_hat does not decrease further
    # division uses g_min
    jc0 = JointController()
    u_paper = jc0.evaluate(meas, ref, z).u
    assert out.u == pytest.approx(u_paper * 0.4 / 0.5, rel=1e-12)


def test_dead_zone_and_sigma_modification():
    jc = JointController(ControllerParams(robust=RobustModification(dead_zone=0.05)))
    z = jc.initial_state()
    small = jc.evaluate(JointMeasurement(0.01, 0.0), JointReference(0.0, 0.0, 0.0), z)
    assert abs(small.s) < 0.05
    np.testing.assert_array_equal(small.zdot[jc.slice_p], 0.0)
    big = jc.evaluate(JointMeasurement(0.1, 0.0), JointReference(0.0, 0.0, 0.0), z)
    assert np.all(big.zdot[jc.slice_p] > 0)
    js = JointController(ControllerParams(robust=RobustModification(sigma=0.1)))
    out = js.evaluate(JointMeasurement(0.0, 0.0), JointReference(0.0, 0.0, 0.0), z)
    np.testing.assert_allclose(out.zdot[js.slice_p], -100 * 0.1 * np.ones(7))


def test_defaults_are_the_paper():
    prm = ControllerParams()
    assert prm.k == (4.0, 10.0) and prm.rho == 0.05 and prm.r == pytest.approx(0.005)
    assert (prm.eta_f, prm.eta_g, prm.eta_p, prm.theta0) == (5.0, 0.05, 100.0, 1.0)
    assert not prm.robust.active
    assert baseline_gains(GainSet.PAPER) == (4.0, 10.0)


def test_pd_law():
    ref = paper_reference_a()
    pd = PDController(ref, 254.0, 135.0)
    q, qd = np.array([0.1, -0.2]), np.array([0.3, 0.0])
    y, yd, _ = ref.evaluate(1.0)
    np.testing.assert_allclose(
        pd.evaluate(1.0, q, qd, np.zeros(0))[0], -254 * (q - y) - 135 * (qd - yd)
    )


def test_computed_torque_linearises_exactly(ur5_plant):
    """With the exact model, ABA(q, qd, tau_ct + friction) = ydd - Kd ed - Kp e."""
    n = ur5_plant.n
    ref = SumOfSines(RNG.normal(size=(n, 2)) * 0.3, np.abs(RNG.normal(size=(n, 2))) + 0.5)
    ct = ComputedTorqueController(ref, ur5_plant, 254.0, 135.0)
    for _ in range(5):
        q, qd, t = RNG.normal(size=n), RNG.normal(size=n), float(RNG.uniform(0, 5))
        tau, _ = ct.evaluate(t, q, qd, np.zeros(0))
        qdd = ur5_plant.forward_dynamics(q, qd, tau + ur5_plant.friction_torque(qd))
        y, yd, ydd = ref.evaluate(t)
        np.testing.assert_allclose(
            qdd, ydd - 135 * (qd - yd) - 254 * (q - y), atol=1e-8 * (1 + np.abs(qdd).max())
        )
