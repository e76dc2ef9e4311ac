"""The stability estimate and the automatic step (issue 16).

Oracles: RK4's stability function in closed form; the paper's closed-form dynamics
(tests/paper_reference.py) and an independent finite-difference Jacobian of the whole
closed-loop right-hand side at states of real runs; real RK4 runs at the chosen step
and at twice it.
"""

from __future__ import annotations

import math

import numpy as np
import paper_reference as P
import pytest
from conftest import example_case

from modarm.errors import SimulationDivergedError, SimulationError
from modarm.sim import simulate
from modarm.sim.config import Backend, Integrator, SimulationConfig
from modarm.sim.experiments import (
    ControllerChoice,
    ControllerKind,
    build_controller,
    paper_case,
)
from modarm.sim.stability import (
    DENSE,
    RK4_REAL_LIMIT,
    closed_loop_jacobian,
    estimate_stiffness,
    rk4_amplification,
    rk4_step_limit,
    sample_states,
    sampled_radius,
)
from modarm.sim.step_plan import STEP_MARGIN, plan_step

FUZZY = ControllerChoice(ControllerKind.FUZZY)


def test_rk4_limit_closed_forms():
    # negative real axis: 1 + z + z^2/2 + z^3/6 + z^4/24 = 1 at z = -2.785293563405...
    assert abs(rk4_amplification(np.array(-RK4_REAL_LIMIT))) == pytest.approx(1.0, abs=1e-12)
    assert rk4_step_limit([-1000.0]) == pytest.approx(RK4_REAL_LIMIT / 1000.0, rel=1e-9)
    # imaginary axis: |R(iy)|^2 = 1 - y^6/72 + y^8/576 = 1 at y = 2 sqrt(2)
    assert rk4_step_limit([5j, -5j]) == pytest.approx(2.0 * math.sqrt(2.0) / 5.0, rel=1e-9)
    # the smallest limit wins; Re > 0 counts by its imaginary part; zero does not limit
    assert rk4_step_limit([-10.0, -1e4, 0.0]) == pytest.approx(RK4_REAL_LIMIT / 1e4, rel=1e-9)
    assert rk4_step_limit([0.0]) == math.inf


def _fd_closed_loop(plant_fd, controller, t, x, n):
    """Independent oracle: central differences of the whole F(t, x) (no Pinocchio derivatives)."""

    def f(xx):
        q, qd, z = xx[:n], xx[n : 2 * n], xx[2 * n :]
        tau, zdot = controller.evaluate(t, q, qd, z)
        return np.concatenate((qd, plant_fd(q, qd, np.asarray(tau)), zdot))

    jac = np.zeros((x.size, x.size))
    for c in range(x.size):
        e = 1e-6 * max(1.0, abs(x[c]))
        xp, xm = x.copy(), x.copy()
        xp[c] += e
        xm[c] -= e
        jac[:, c] = (f(xp) - f(xm)) / (2 * e)
    return jac


def _run_states(case, duration, step):
    ctrl = build_controller(FUZZY, case)
    cfg = SimulationConfig(duration=duration, step=step, backend=Backend.FAST, progress=False)
    res = simulate(case.robot.plant, ctrl, case.q0, case.qd0, cfg)
    idx = np.linspace(0, len(res.t_z) - 1, 12).astype(int)
    p12, p22 = ctrl.params.s_gains
    out = []
    for k in idx:
        i = int(np.searchsorted(res.t, res.t_z[k]))
        q = res.q[i].copy()
        # J of the piecewise-smooth F is taken where sgn(s_i) is constant: a joint sliding
        # on s_i ~ 0 is moved 1e-3 rad off it (s_i ~ 1.25e-3 >> the differencing step)
        s = p12 * res.e[i] + p22 * res.ed[i]
        q[np.abs(s) < 1e-3] += 1e-3
        out.append((float(res.t_z[k]), np.concatenate((q, res.qd[i], res.z[k]))))
    return ctrl, out


@pytest.mark.parametrize(
    ("name", "mass", "coriolis", "gravity"),
    [
        ("paper_a", P.mass_a, P.coriolis_a, P.gravity_a),
        ("paper_b", P.mass_b, P.coriolis_b, P.gravity_b),
    ],
)
def test_estimate_bounds_true_eigenvalue_paper(name, mass, coriolis, gravity):
    """Closed forms: the paper's M, C, G; the true |lambda| at 12 states of a 4 s run."""
    case = paper_case(name)
    plant = case.robot.plant
    ctrl, states = _run_states(case, 4.0, 5e-5)
    est = estimate_stiffness(plant, ctrl, 4.0)

    def qdd(q, qd, tau):
        tau = tau + plant.friction_torque(qd)
        return np.linalg.solve(mass(q), tau - coriolis(q, qd) @ qd - gravity(q))

    true = 0.0
    for t, x in states:
        jac = _fd_closed_loop(qdd, ctrl, t, x, 2)
        true = max(true, float(np.max(np.abs(np.linalg.eigvals(jac)))))
    assert est.lambda_bound >= true
    # and the estimate is not loose: within 10 % + the bound factor of the truth
    assert est.lambda_bound <= 1.25 * true
    # the closed form (k2 + p22 / r) lambda_max(M^-1) at g_hat = 1 of the module docstring
    prm = ctrl.params
    kd_eff = prm.k[1] + prm.s_gains[1] / prm.r
    _, dense = sample_states(ctrl, 4.0, DENSE)
    lam_cf = max(kd_eff * max(np.linalg.eigvalsh(np.linalg.inv(mass(x[:2])))) for x in dense)
    # (the paper prints 4-digit coefficients, 0.1166 for 7/60; the bound adds the damping)
    assert est.bound == pytest.approx(lam_cf, rel=5e-3)


@pytest.mark.parametrize("name", ["ur5", "ur3"])
def test_estimate_bounds_true_eigenvalue_arms(name):
    """Two example-robot-data arms: the true |lambda| (FD of pinocchio.aba) along a run."""
    import pinocchio as pin

    case = example_case(name)
    plant = case.robot.plant
    n = plant.n
    step = 5e-5 if name == "ur5" else 1e-5
    ctrl, states = _run_states(case, 0.5, step)
    est = estimate_stiffness(plant, ctrl, 0.5)
    data = plant.model.createData()

    def qdd(q, qd, tau):
        return pin.aba(plant.model, data, q, qd, tau + plant.friction_torque(qd))

    true = 0.0
    for t, x in states[::3]:
        jac = _fd_closed_loop(qdd, ctrl, t, x, n)[: 2 * n, : 2 * n]
        true = max(true, float(np.max(np.abs(np.linalg.eigvals(jac)))))
    assert true <= est.lambda_bound <= 1.25 * true


def test_jacobian_matches_finite_differences():
    """The Jacobian (Pinocchio derivatives + controller differences) equals a plain FD one."""
    import pinocchio as pin

    case = example_case("ur5")
    plant = case.robot.plant
    ctrl = build_controller(FUZZY, case)
    n = plant.n
    y, yd, _ = ctrl.reference.evaluate(0.3)
    x = np.concatenate((y + 0.05, yd + 0.01, ctrl.initial_state() * 1.1))
    data = plant.model.createData()

    def qdd(q, qd, tau):
        return pin.aba(plant.model, data, q, qd, tau + plant.friction_torque(qd))

    ref = _fd_closed_loop(qdd, ctrl, 0.3, x, n)
    got = closed_loop_jacobian(plant, ctrl, 0.3, x[:n], x[n : 2 * n], x[2 * n :])
    assert np.max(np.abs(got - ref)) <= 1e-5 * np.max(np.abs(ref))


def test_auto_step_stable_twice_diverges():
    """UR3: RK4 at the automatic step tracks; at twice the step it diverges."""
    case = example_case("ur3")
    ctrl = build_controller(FUZZY, case)
    est = estimate_stiffness(case.robot.plant, ctrl, 0.1)
    plan = plan_step(est, ctrl, 0.1, integrator=Integrator.RK4)
    assert plan.integrator is Integrator.RK4
    assert plan.step <= STEP_MARGIN * est.rk4_step
    assert 2 * plan.step > est.rk4_step
    run = dict(duration=0.1, backend=Backend.FAST, progress=False)
    res = simulate(
        case.robot.plant, ctrl, case.q0, case.qd0, SimulationConfig(step=plan.step, **run)
    )
    assert np.all(np.isfinite(res.q)) and np.max(np.abs(res.qd)) < 50.0
    with pytest.raises(SimulationDivergedError):
        simulate(
            case.robot.plant, ctrl, case.q0, case.qd0, SimulationConfig(step=2 * plan.step, **run)
        )


def test_plan_warnings_and_choices():
    case = example_case("so101")
    ctrl = build_controller(FUZZY, case)
    est = estimate_stiffness(case.robot.plant, ctrl, 10.0)
    # the paper's step is 180 x beyond RK4's bound on SO-101
    explicit = plan_step(est, ctrl, 10.0, step=5e-5, integrator=Integrator.RK4)
    assert any("beyond RK4's stability bound" in w for w in explicit.warnings)
    rk4 = plan_step(est, ctrl, 10.0, integrator=Integrator.RK4, budget=60.0)
    assert rk4.step < 3e-7 and any("--integrator stiff" in w for w in rk4.warnings)
    auto = plan_step(est, ctrl, 10.0)
    assert auto.integrator is Integrator.STIFF and auto.step == 5e-5 and not auto.warnings
    # the paper's configuration keeps the paper's step with RK4, silently
    pa = paper_case("paper_a")
    ca = build_controller(FUZZY, pa)
    plan_a = plan_step(estimate_stiffness(pa.robot.plant, ca, 20.0), ca, 20.0)
    assert (plan_a.integrator, plan_a.step, plan_a.warnings) == (Integrator.RK4, 5e-5, ())
    # computed torque declares no linear high-gain part: AUTO keeps RK4; STIFF, when asked,
    # runs with the law explicit and says so (issue 20)
    ct = build_controller(ControllerChoice(ControllerKind.CT, None), case)
    est_ct = estimate_stiffness(case.robot.plant, ct, 1.0)
    assert plan_step(est_ct, ct, 1.0).integrator is Integrator.RK4
    asked = plan_step(est_ct, ct, 1.0, integrator=Integrator.STIFF)
    assert asked.integrator is Integrator.STIFF
    assert any("declares no linear high-gain part" in w for w in asked.warnings)
    with pytest.raises(SimulationError, match="rk4"):  # the sampled mode: never stiff
        plan_step(est_ct, ct, 1.0, integrator=Integrator.STIFF, control_period=1e-3)
    assert est_ct.lambda_bound < 1e3  # edd + Kd ed + Kp e = 0


def test_sampled_period_limit_paper_a():
    """ZOH: T_s = 1e-4 s tracks on paper_a and draws no warning; 2e-4 s (leaves at 11.4 s),
    5e-4 s and 1e-3 s (leave within 0.5 s) draw one; the linear map is unstable at 5e-4 s."""
    pa = paper_case("paper_a")
    ctrl = build_controller(FUZZY, pa)
    est = estimate_stiffness(pa.robot.plant, ctrl, 20.0, sampled=True)
    assert 2e-4 < est.period_max < 5e-4
    assert not plan_step(est, ctrl, 20.0, control_period=1e-4).warnings
    for period in (2e-4, 5e-4, 1e-3):
        assert plan_step(est, ctrl, 20.0, control_period=period).warnings
    from modarm.sim.stability import _pieces

    x = est.states[0]
    lin, dtau, _ = _pieces(pa.robot.plant, ctrl, 0.0, x[:2], x[2:4], x[4:])
    assert sampled_radius(lin, dtau, 1e-4) < 1.0 < sampled_radius(lin, dtau, 5e-4)


def test_reproduce_auto_step_is_the_papers():
    """`modarm reproduce --step auto` (the default) keeps the paper's 5e-5 s on both
    configurations: the reproduction is unchanged."""
    from modarm.sim.config import DEFAULT_STEP
    from modarm.studies.reproduction import auto_step

    assert auto_step(["paper_a", "paper_b"], 20.0) == DEFAULT_STEP == 5e-5
