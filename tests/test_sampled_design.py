"""The sampled-data design (docs/sampled_design.md): its stability bound against the spectral
radius of the linearised sampled loop with delay, its local inertia bound, its T_s -> 0 limit.

Oracles: the eigenvalues of the loop's transition matrix (numpy), built by
:func:`~modarm.sampled.local_loop.loop_matrix` from the exact one-period flow; the
closed-form bound (3) of the note; the paper's M(q) of configuration a (its 4 digits).
Tolerances: "just inside / outside" is 1e-4 relative in mu; the spectral radius must then be
on its side of 1 (the distance of a simple root from the unit circle is O(1e-4) there). The
theta_f integral's bound K_max (bisected to 1e-6): 0.99 K_max stable, 1.01 K_max unstable.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from modarm.assembly.robot import load_robot
from modarm.control import ControllerParams
from modarm.sampled.design import (
    DEFAULT_ELEMENTS,
    Element,
    JointDrive,
    SampledDesign,
    design,
    design_joint,
    linear_part,
    paper_period,
)
from modarm.sampled.inertia import InertiaBound, coupling_number, local_inertia
from modarm.sampled.local_loop import (
    DriveTiming,
    IntegralAction,
    SampledDesignError,
    a_max,
    integral_gain_max,
    loop_matrix,
    mu_max,
    spectral_radius,
)
from modarm.util.paths import ASSEMBLIES_DIR

EPS = 1e-4
ASSEMBLIES = ("paper_a", "arm4", "hebi_A-2085-06", "improv_6dof")
DELAY = DriveTiming(1e-3)
HEBI = DriveTiming(1e-3, torque_lag=5e-4, velocity_filter=2e-3)
"""The `hebi` profile's drive: 1 kHz, one-period delay, 0.5 ms lag, differenced velocity
filtered with 2 ms (modarm.actuation.profile)."""

PAPER = ControllerParams()


@pytest.fixture(scope="module")
def robots():
    return {n: load_robot(ASSEMBLIES_DIR / f"{n}.yaml") for n in ASSEMBLIES}


def _mass(model, q):
    m = pin.crba(model, model.createData(), q)
    return np.triu(m) + np.triu(m, 1).T


def _configurations(model, count, seed):
    rng = np.random.default_rng(seed)
    lo = np.maximum(
        np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi), -np.pi
    )
    hi = np.minimum(
        np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi), np.pi
    )
    if model.nq != model.nv:  # continuous joints (HEBI): (cos, sin) pairs
        return [pin.randomConfiguration(model) for _ in range(count)]
    return [rng.uniform(lo, hi) for _ in range(count)]


@pytest.mark.parametrize("rho_r", [1e-4, 0.00188, 0.05, 0.2, 0.4])
def test_closed_form_bound_against_the_spectral_radius_of_one_mode(rho_r):
    """(3): 0 < mu k_d T < a_max(k_p T / k_d); mu just inside -> radius < 1, outside -> > 1."""
    t, kd = 1e-3, 135.0
    kp = rho_r * kd / t
    mu = a_max(rho_r) / (kd * t)
    assert spectral_radius(DELAY, kp, kd, mu * (1 - EPS)) < 1.0
    assert spectral_radius(DELAY, kp, kd, mu * (1 + EPS)) > 1.0
    assert mu_max(DELAY, kp, kd) == mu
    # the bisection of the general path finds the same bound on the closed-form drive
    general = dataclasses.replace(DELAY, torque_lag=1e-12)
    assert mu_max(general, kp, kd, rel_tol=1e-7) == pytest.approx(mu, rel=1e-5)


def test_characteristic_polynomial_of_one_mode():
    """det(z I - A) = z^3 - 2 z^2 + (1 + a + beta/2) z + (beta/2 - a), a = mu k_d T,
    beta = mu k_p T^2 (the note, section 2)."""
    t, kp, kd, mu = 1e-3, 254.0, 135.0, 3.0
    a, beta = mu * kd * t, mu * kp * t * t
    coeffs = np.poly(loop_matrix(DELAY, kp, kd, mu))
    np.testing.assert_allclose(coeffs, [1.0, -2.0, 1 + a + beta / 2, beta / 2 - a], atol=1e-12)


@pytest.mark.parametrize("name", ASSEMBLIES)
@pytest.mark.parametrize("timing", [DELAY, HEBI], ids=["delay", "hebi"])
def test_derived_bound_against_the_spectral_radius_of_the_assembled_loop(robots, name, timing):
    """The whole linearised loop of an assembly (M(q), n joints, each with the drive) at
    seeded q with the design's floors as g_hat: scaled so that lambda_max(G) sits just
    inside / just outside the one-mode bound, its spectral radius is < 1 / > 1."""
    model = robots[name].model
    m = local_inertia(model)
    drive = [JointDrive(float(mi), math.inf, timing) for mi in m]
    joints = design(PAPER, drive).joints
    c = np.array([1.0 / j.g_floor for j in joints])
    lin = joints[0]
    kp, kd = lin.kp, lin.kd
    bound = mu_max(timing, kp, kd)
    for q in _configurations(model, 3, seed=11):
        g = np.linalg.inv(_mass(model, q)) @ np.diag(c)
        top = float(np.linalg.eigvals(g).real.max())
        inside = spectral_radius(timing, kp, kd, g * (bound / top) * (1 - EPS))
        outside = spectral_radius(timing, kp, kd, g * (bound / top) * (1 + EPS))
        assert inside < 1.0 < outside, (name, q, inside, outside)


@pytest.mark.parametrize("name", ASSEMBLIES)
@pytest.mark.parametrize("timing", [DELAY, HEBI], ids=["delay", "hebi"])
def test_design_holds_the_assembled_loop_where_the_coupling_allowance_holds(robots, name, timing):
    """With g_hat at the floors (the worst case) and the boundary layer's slope, the whole
    linearised loop is stable at every seeded q with kappa_m(q) <= kappa_bar; kappa_m stays
    below the default allowance on these assemblies (note, section 3)."""
    model = robots[name].model
    m = local_inertia(model)
    opts = SampledDesign()
    joints = design(PAPER, [JointDrive(float(mi), math.inf, timing) for mi in m], opts).joints
    floors = np.array([j.g_floor for j in joints])
    slope = joints[0].g_floor / joints[0].layer_c  # p_hat / phi at g_hat = g_min (same for all)
    p = PAPER.p if joints[0].r == PAPER.r else None
    p12, p22 = (p[0, 1], p[1, 1]) if p is not None else (PAPER.p[0, 1], PAPER.p[1, 1])
    kp, kd = joints[0].kp + p12 * slope, joints[0].kd + p22 * slope
    for q in _configurations(model, 20, seed=5):
        mass = _mass(model, q)
        kappa = coupling_number(mass, m)
        assert kappa <= opts.coupling, (name, kappa)
        g = np.linalg.inv(mass) @ np.diag(1.0 / floors)
        assert spectral_radius(timing, kp, kd, g) < 1.0, (name, q)


def test_paper_parameters_exceed_the_budget_where_the_study_saw_them_fail(robots):
    """The paper's law (g_hat = 1, r = 0.005) at 1 kHz with the delay on paper_a: the loop's
    worst mode is lambda_max(M^-1) >> 7.40, the bound (3) (the study: diverges)."""
    model = robots["paper_a"].model
    q = np.array([0.0, 0.0])  # stretched: the weakest direction of M
    top = float(np.linalg.eigvalsh(np.linalg.inv(_mass(model, q))).max())
    kp, kd = PAPER.fair_gains()
    assert top > mu_max(DELAY, kp, kd)
    assert spectral_radius(DELAY, kp, kd, np.linalg.inv(_mass(model, q))) > 1.0


def test_local_inertia_bounds_every_diagonal_entry(robots):
    """(4): M_ii(q) >= m_i at seeded q; for paper_a m = (1/30 + 4 x 0.15^2, 0.1233) and
    M_22 = 0.1233 for every q (the paper's M, configuration a)."""
    for name, robot in robots.items():
        model = robot.model
        m = local_inertia(model)
        assert np.all(m > 0.0), name
        for q in _configurations(model, 20, seed=3):
            assert np.all(np.diag(_mass(model, q)) >= m * (1 - 1e-12)), name
    m = local_inertia(robots["paper_a"].model)
    np.testing.assert_allclose(m, [1 / 30 + 4 * 0.15**2, 0.1233], atol=5e-5)


def test_rotor_bound_is_rigorous_for_the_coupled_loop(robots):
    """With m = J (the armature), M >= diag(J): kappa_m <= 1 at every q."""
    for name in ("arm4", "improv_6dof"):
        model = robots[name].model
        m = local_inertia(model, InertiaBound.ROTOR)
        np.testing.assert_array_equal(m, np.asarray(model.armature))
        for q in _configurations(model, 20, seed=4):
            assert coupling_number(_mass(model, q), m) <= 1.0 + 1e-12, name


def test_design_reduces_to_the_paper_as_the_period_goes_to_zero():
    """Section 6: below paper_period r = r_paper and rho = rho exactly; g_min -> 0 linearly
    in T_s (g_min / T_s constant to 1 %); g_hat(0) = theta_0 and the adaptation scale 1;
    the layer's width factor proportional to T_s."""
    t1 = paper_period(PAPER, DELAY)
    assert 5e-4 < t1 < 1.5e-3
    ratios = []
    for t in (1e-5, 1e-6, 1e-7):
        j = design_joint(PAPER, JointDrive(0.1233, math.inf, DriveTiming(t)))
        assert (j.r, j.rho, j.kp, j.kd) == (PAPER.r, PAPER.rho, *PAPER.fair_gains())
        assert j.theta_g0 == PAPER.theta0 and j.eta_scale == 1.0 and j.eta_scale_f == 1.0
        assert j.fhat_gain_max > 1e3 * PAPER.eta_f  # the cap is far from binding
        # phi = n_phi (1 + d) p_22 kappa_bar T_s p_hat / (m g_hat): proportional to T_s
        assert j.layer_c == pytest.approx(2.0 * 2.0 * PAPER.p[1, 1] * 5.0 * t / 0.1233, rel=1e-12)
        ratios.append(j.g_floor / t)
    for a, b in zip(ratios, ratios[1:], strict=False):
        assert b == pytest.approx(a, rel=1e-2)
    # just above paper_period the high-gain element starts to act
    above = design_joint(PAPER, JointDrive(0.1233, math.inf, DriveTiming(1.5 * t1)))
    assert above.r > PAPER.r and above.rho == pytest.approx(math.sqrt(above.r / 2))


def test_elements_are_switchable_and_named():
    drive = JointDrive(0.1233, 500.0, HEBI)
    full = design_joint(PAPER, drive)
    assert full.g_floor is not None and full.layer_c is not None and not full.predict
    assert full.anti_windup_limit == 500.0
    bare = design_joint(PAPER, drive, SampledDesign(elements=frozenset()))
    assert (bare.r, bare.g_floor, bare.layer_c, bare.anti_windup_limit) == (
        PAPER.r,
        None,
        None,
        None,
    )
    assert bare.eta_scale == bare.eta_scale_f == 1.0 and bare.theta_g0 == PAPER.theta0
    assert bare.fhat_gain_max is None
    uncapped = design_joint(
        PAPER, drive, SampledDesign(elements=DEFAULT_ELEMENTS - {Element.ADAPTATION_CAP})
    )
    assert uncapped.eta_scale_f == uncapped.eta_scale == full.eta_scale
    assert uncapped.fhat_gain_max is None and full.fhat_gain_max is not None
    pred = design_joint(
        PAPER, drive, SampledDesign(elements=DEFAULT_ELEMENTS | {Element.PREDICTION})
    )
    assert pred.predict and pred.timing.predict
    rec = full.to_dict()
    assert rec["timing"]["velocity_filter"] == 2e-3 and rec["g_floor"] == full.g_floor
    assert rec["eta_scale_f"] == full.eta_scale_f and rec["fhat_gain_max"] == full.fhat_gain_max


def test_bad_input_is_named():
    with pytest.raises(SampledDesignError, match="inertia"):
        JointDrive(0.0, 1.0, DELAY)
    with pytest.raises(SampledDesignError, match="period"):
        DriveTiming(0.0)
    with pytest.raises(SampledDesignError, match="predict"):
        DriveTiming(1e-3, delay=False, predict=True)
    with pytest.raises(SampledDesignError, match="coupling"):
        SampledDesign(coupling=0.5)
    with pytest.raises(SampledDesignError, match="elements"):
        SampledDesign(elements=frozenset({"gain_floor"}))


@pytest.mark.parametrize("timing", [DELAY, HEBI], ids=["delay", "hebi"])
def test_an_assembly_beyond_the_coupling_allowance_breaks_the_design_until_it_is_raised(timing):
    """example-robot-data's double pendulum (no armature, light links) couples beyond the
    default allowance: kappa_m(q) reaches 9.9 > kappa_bar = 5 at seeded q, and there the
    whole linearised loop with g_hat at the floors is unstable (radius > 1; the bound is
    sufficient, so every q with kappa_m <= kappa_bar stays stable); with kappa_bar = 10, above
    every kappa_m measured, it is stable at every q (the closed-loop runs of the deployment
    suite diverge at kappa_bar = 5 and track with coupling=10: docs/sampled_design.md)."""
    from modarm.assembly.example_robots import load_example_robot

    model = load_example_robot("double_pendulum").model
    m = local_inertia(model)
    qs = np.random.default_rng(5).uniform(-np.pi, np.pi, (40, model.nq))  # no joint limits
    masses = [_mass(model, q) for q in qs]
    kappa = np.array([coupling_number(mass, m) for mass in masses])

    def radii(coupling):
        opts = SampledDesign(coupling=coupling)
        joints = design(PAPER, [JointDrive(float(mi), math.inf, timing) for mi in m], opts).joints
        floors = np.array([j.g_floor for j in joints])
        slope = joints[0].g_floor / joints[0].layer_c  # p_hat / phi at g_hat = g_min
        kp = joints[0].kp + PAPER.p[0, 1] * slope
        kd = joints[0].kd + PAPER.p[1, 1] * slope
        g = [np.linalg.inv(mass) @ np.diag(1.0 / floors) for mass in masses]
        return np.array([spectral_radius(timing, kp, kd, gi) for gi in g])

    assert 9.5 < kappa.max() < 10.0
    default = radii(SampledDesign().coupling)
    assert np.any(default > 1.0)
    assert np.all(kappa[default > 1.0] > SampledDesign().coupling)
    assert np.all(radii(10.0) < 1.0)


# --- the theta_f law as an integral state: K_max and the cap on eta_f ------------------------

INDUSTRIAL = DriveTiming(1e-3, torque_lag=2e-4, velocity_filter=5e-4)
"""The `industrial` profile's drive at 1 kHz: delay, 0.2 ms lag, 0.5 ms velocity filter."""


def _augmented_by_hand(timing, kp, kd, mu, k, p12, p22):
    """The loop with F built from the frozen loop alone (no IntegralAction): the effect of
    w -> w + c is the column of a unit e (the law reads e directly, w = -kp e - ...), the
    sensed ed is read off the k_d derivative, and F+ = F + T K s is appended."""
    a0 = loop_matrix(timing, kp, kd, mu)
    v = -(loop_matrix(timing, kp + 1.0, kd, mu) - a0)[:, 0]  # d(next state) / d w
    ded = -(loop_matrix(timing, kp, kd + 1.0, mu) - a0)
    row = int(np.argmax(np.abs(v)))
    ed_row = ded[row] / v[row]  # ed as the law reads it, a row over the state
    e_row = np.zeros(a0.shape[0])
    e_row[0] = 1.0
    n = a0.shape[0]
    out = np.zeros((n + 1, n + 1))
    out[:n, :n] = a0
    out[:n, n] = -v
    out[n, :n] = timing.period * k * (p12 * e_row + p22 * ed_row)
    out[n, n] = 1.0
    return out


@pytest.mark.parametrize("timing", [DELAY, HEBI, INDUSTRIAL], ids=["delay", "hebi", "industrial"])
def test_integral_state_is_the_frozen_loop_with_w_minus_f(timing):
    """loop_matrix with IntegralAction equals the frozen loop with F appended by hand (1e-12)."""
    kp, kd, p12, p22, mu, k = 254.0, 135.0, 2.2, 0.67, 1.7, 3.0e4
    got = loop_matrix(timing, kp, kd, mu, IntegralAction(k, p12, p22))
    want = _augmented_by_hand(timing, kp, kd, mu, k, p12, p22)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    # K = 0: the frozen loop's eigenvalues and F's own z = 1
    zero = np.sort_complex(
        np.linalg.eigvals(loop_matrix(timing, kp, kd, mu, IntegralAction(0, 1, 1)))
    )
    frozen = np.sort_complex(np.append(np.linalg.eigvals(loop_matrix(timing, kp, kd, mu)), 1.0))
    np.testing.assert_allclose(zero, frozen, atol=1e-9)


CAP_CASES = [
    ("example:so101", 5, HEBI),  # the gripper: 1.6e-5 kg.m^2, no armature, no friction
    ("hebi_A-2085-06", 5, INDUSTRIAL),  # a HEBI wrist: 4e-6 kg.m^2, 0.1 N.m.s/rad
    ("paper_a", 1, DELAY),  # the paper's second link, true velocity
    ("improv_6dof", 0, HEBI),  # rotor-dominated
]


def _model(name):
    if name.startswith("example:"):
        from modarm.assembly.example_robots import load_example_robot

        return load_example_robot(name.split(":", 1)[1]).model
    return load_robot(ASSEMBLIES_DIR / f"{name}.yaml").model


@pytest.mark.parametrize("name, joint, timing", CAP_CASES, ids=[c[0] for c in CAP_CASES])
def test_integral_bound_against_the_spectral_radius_and_the_cap(name, joint, timing):
    """K_max of a joint's design: the loop with F (the layer's slope, mu = 1 / (m g_min), the
    joint's own worst gain at its floor, its viscous friction b as d = b g_min) is stable at
    0.99 K_max and not at 1.01 K_max; and eta_f's scale is min(the adaptation scale,
    K_max / eta_f), eta_p's the scale."""
    model = _model(name)
    m = float(local_inertia(model)[joint])
    b = float(model.damping[joint])
    j = design_joint(PAPER, JointDrive(m, math.inf, timing, b))
    lin = linear_part(PAPER.k, PAPER.q, j.r, j.rho)
    assert (lin.kp, lin.kd) == (j.kp, j.kd) and j.damping == b
    slope = j.g_floor / j.layer_c  # p_hat / phi at g_hat = g_min, in acceleration units
    kp, kd = lin.kp + lin.p12 * slope, lin.kd + lin.p22 * slope
    mu, d = 1.0 / (m * j.g_floor), b * j.g_floor
    k_max = j.fhat_gain_max
    assert 0.0 < k_max < math.inf
    assert k_max == pytest.approx(
        integral_gain_max(timing, kp, kd, lin.p12, lin.p22, mu, d), rel=1e-12
    )

    def radius(k):
        return spectral_radius(timing, kp, kd, mu, IntegralAction(k, lin.p12, lin.p22), d)

    assert radius(0.99 * k_max) < 1.0 < radius(1.01 * k_max), (name, k_max)
    assert j.eta_scale_f == min(j.eta_scale, k_max / PAPER.eta_f)
    assert PAPER.eta_f * j.eta_scale_f <= k_max


def test_the_wrists_friction_lifts_its_cap():
    """hebi_A-2085-06's wrist (m = 4e-6 kg.m^2, b = 0.1 N.m.s/rad: b / m = 2.5e4 1/s) under
    `hebi`: without its friction the cap binds (K_max 3.3e4 < eta_f / m = 1.25e6), with it
    K_max is 1.8e7 and eta_f keeps its scale."""
    model = _model("hebi_A-2085-06")
    m, b = float(local_inertia(model)[5]), float(model.damping[5])
    assert (m, b) == (pytest.approx(4e-6, rel=1e-3), 0.1)
    dry = design_joint(PAPER, JointDrive(m, math.inf, HEBI))
    wet = design_joint(PAPER, JointDrive(m, math.inf, HEBI, b))
    assert dry.fhat_gain_max == pytest.approx(3.31e4, rel=2e-3) and dry.eta_scale_f < dry.eta_scale
    assert wet.fhat_gain_max > 1e7 and wet.eta_scale_f == wet.eta_scale == dry.eta_scale


@pytest.mark.parametrize("lag", [0.0, 5e-4])
def test_the_damped_flow_against_its_closed_form(lag):
    """e' = ed, ed' = mu (v - d ed) over one period from loop_matrix (the matrix exponential of
    the block system), against the closed form with c = mu d (no lag; 1e-12), and the lag's
    flow tending to the undamped one as d -> 0 (1e-9)."""
    t, mu, d = 1e-3, 0.8, 2.0e3
    timing = DriveTiming(t, delay=True, torque_lag=lag)
    a = loop_matrix(timing, 0.0, 0.0, mu, damping=d)  # zero gains: the flow and the hold
    pending = 3 if lag else 2
    if lag == 0.0:
        c = mu * d
        x = math.exp(-c * t)
        want = np.array(
            [
                [1.0, (1 - x) / c, mu / c * (t - (1 - x) / c)],
                [0.0, x, mu / c * (1 - x)],
            ]
        )
        np.testing.assert_allclose(a[:2, [0, 1, pending]], want, rtol=1e-12, atol=1e-15)
    small = loop_matrix(timing, 254.0, 135.0, mu, damping=1e-9)
    np.testing.assert_allclose(small, loop_matrix(timing, 254.0, 135.0, mu), atol=1e-9)


def test_the_cap_binds_on_so101s_light_joints_under_hebi():
    """so101 under `hebi` (every joint's floor at 1 / m_i, so mu = 1): K_max = 3.31e4, the
    cap 6.6e3 binds on the four joints whose scale 1 / m_i exceeds it, not on the two
    heavy ones (1019, 872)."""
    m = local_inertia(_model("example:so101"))
    joints = design(PAPER, [JointDrive(float(mi), math.inf, HEBI) for mi in m]).joints
    for mi, j in zip(m, joints, strict=True):
        assert 1.0 / (mi * j.g_floor) == pytest.approx(1.0, rel=1e-3)
        assert j.fhat_gain_max == pytest.approx(3.31e4, rel=2e-3)
    capped = [j.eta_scale_f < j.eta_scale for j in joints]
    assert capped == [True, False, False, True, True, True]
