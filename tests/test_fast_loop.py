"""The fast closed loop reproduces the reference loop (same step, same semantics).

Trajectories must agree within 1e-9 rad (positions) at the same RK4 step, on paper_a
and on arm3_spatial (joint friction and rotor inertia), for both plant evaluations of
the fast path (compiled ABA, pinocchio.aba per stage); recording grids, divergence
reports and the named deviations of the controller agree too. No timing here.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modarm.control.decentralized import DecentralizedController
from modarm.control.params import ControllerParams, FuzzyConfig, RobustModification
from modarm.errors import SimulationDivergedError, SimulationError
from modarm.fast import fast_loop, simulate_fast
from modarm.fast.loop import PlantKind
from modarm.fuzzy import MembershipKind, RuleBase
from modarm.paths import ASSEMBLIES_DIR
from modarm.robot import load_robot
from modarm.sim import Backend, ControlMode, SimulationConfig, simulate
from modarm.sim.reference import run_reference_loop
from modarm.trajectories import default_reference, paper_reference_a

TOL_Q = 1e-9  # [rad], [rad/s]


@pytest.fixture(scope="module")
def paper_a():
    return load_robot(ASSEMBLIES_DIR / "paper_a.yaml")


@pytest.fixture(scope="module")
def arm3():
    return load_robot(ASSEMBLIES_DIR / "arm3_spatial.yaml")


def _x0(ctrl, q0):
    n = len(q0)
    return np.concatenate((q0, np.zeros(n), ctrl.initial_state()))


def _compare(ref, out, tol=TOL_Q):
    assert out.steps == ref.steps
    np.testing.assert_array_equal(out.t, ref.t)
    np.testing.assert_array_equal(out.t_z, ref.t_z)
    assert out.q.shape == ref.q.shape and out.z.shape == ref.z.shape
    assert np.abs(out.q - ref.q).max() <= tol
    assert np.abs(out.qd - ref.qd).max() <= tol
    # torque and adaptive state: the same arithmetic up to rounding (tau ~ 1e2 N.m)
    assert np.abs(out.tau - ref.tau).max() <= 1e-9 * max(1.0, np.abs(ref.tau).max())
    assert np.abs(out.z - ref.z).max() <= 1e-9 * max(1.0, np.abs(ref.z).max())


@pytest.mark.parametrize("plant_kind", [PlantKind.COMPILED, PlantKind.PINOCCHIO])
def test_paper_a_matches_reference(paper_a, plant_kind):
    ctrl = DecentralizedController(paper_reference_a())
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    cfg = SimulationConfig(duration=0.5, record_every=1, state_record_every=7, progress=False)
    ref = run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    out = fast_loop(paper_a.plant, ctrl, x0, cfg, plant_kind=plant_kind)
    _compare(ref, out)
    # the run is not trivial: the error starts at ~1.5 rad and the controller acts
    assert np.abs(ref.q[0] - ref.q[-1]).max() > 0.5


@pytest.mark.parametrize("plant_kind", [PlantKind.COMPILED, PlantKind.PINOCCHIO])
def test_arm3_with_friction_matches_reference(arm3, plant_kind):
    plant = arm3.plant
    assert np.any(plant.damping > 0) and np.any(np.asarray(plant.model.armature) > 0)
    traj = default_reference(plant.lower_limits, plant.upper_limits)
    ctrl = DecentralizedController(traj)
    q0 = traj.evaluate(0.0)[0] + np.array([0.3, -0.2, 0.25])
    x0 = _x0(ctrl, q0)
    cfg = SimulationConfig(duration=0.5, record_every=3, state_record_every=11, progress=False)
    ref = run_reference_loop(plant, ctrl, x0, cfg)
    out = fast_loop(plant, ctrl, x0, cfg, plant_kind=plant_kind)
    _compare(ref, out)


@pytest.mark.parametrize(
    "params",
    [
        ControllerParams(robust=RobustModification(g_min=1.2, dead_zone=0.05, sigma=0.01)),
        ControllerParams(fuzzy=FuzzyConfig(kind=MembershipKind.TRIANGULAR, rules=RuleBase.GRID)),
        ControllerParams(fuzzy=FuzzyConfig(rules=RuleBase.GRID, count=5, width_factor=0.7)),
    ],
    ids=["deviations-on", "triangular-grid", "gaussian-grid-5"],
)
def test_controller_options_match_reference(paper_a, params):
    """Projection (active from t = 0: g_hat = 1 < g_min), dead zone, sigma, other bases."""
    ctrl = DecentralizedController(paper_reference_a(), params)
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    cfg = SimulationConfig(duration=0.1, record_every=1, state_record_every=1, progress=False)
    ref = run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    out = fast_loop(paper_a.plant, ctrl, x0, cfg)
    _compare(ref, out)


def test_recording_grid_not_dividing_the_run(paper_a):
    ctrl = DecentralizedController(paper_reference_a())
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    cfg = SimulationConfig(
        duration=0.0503, record_every=7, state_record_every=13, check_every=4, progress=False
    )
    assert cfg.n_steps % 7 and cfg.n_steps % 13 and cfg.n_steps % 4
    ref = run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    out = fast_loop(paper_a.plant, ctrl, x0, cfg)
    _compare(ref, out)
    assert out.t[-1] == pytest.approx(cfg.n_steps * cfg.step)


@pytest.mark.parametrize("plant_kind", [PlantKind.COMPILED, PlantKind.PINOCCHIO])
@pytest.mark.parametrize("bound", ["error", "velocity"])
def test_divergence_reported_like_the_reference(paper_a, plant_kind, bound):
    ctrl = DecentralizedController(paper_reference_a())
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    kw = {"max_error": 1.2} if bound == "error" else {"max_velocity": 3.0}
    cfg = SimulationConfig(
        duration=0.5, record_every=2, state_record_every=3, check_every=5, progress=False, **kw
    )
    with pytest.raises(SimulationDivergedError) as e_ref:
        run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    with pytest.raises(SimulationDivergedError) as e_fast:
        fast_loop(paper_a.plant, ctrl, x0, cfg, plant_kind=plant_kind)
    r, f = e_ref.value, e_fast.value
    assert (f.time, f.joint, f.quantity) == (r.time, r.joint, r.quantity)
    assert 0.0 < f.time < 0.5
    _compare(r.partial, f.partial)


def test_non_finite_state_is_reported(paper_a):
    """A non-finite adaptive state poisons the first step: same time, joint and quantity."""
    ctrl = DecentralizedController(paper_reference_a())
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    x0[4:] = np.nan
    cfg = SimulationConfig(duration=0.01, progress=False)
    with pytest.raises(SimulationDivergedError) as e_ref:
        run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    with pytest.raises(SimulationDivergedError) as e_fast:
        fast_loop(paper_a.plant, ctrl, x0, cfg)
    assert (e_fast.value.time, e_fast.value.joint, e_fast.value.quantity) == (
        e_ref.value.time,
        e_ref.value.joint,
        e_ref.value.quantity,
    )


def test_simulate_backend_fast(paper_a):
    ctrl = DecentralizedController(paper_reference_a())
    cfg = SimulationConfig(duration=0.2, progress=False)
    ref = simulate(paper_a.plant, ctrl, [2.0, 2.0], config=cfg)
    fast = simulate(
        paper_a.plant, ctrl, [2.0, 2.0], config=dataclasses.replace(cfg, backend=Backend.FAST)
    )
    also = simulate_fast(paper_a.plant, ctrl, [2.0, 2.0], config=cfg)
    for res in (fast, also):
        assert res.record["simulation"]["backend"] == "fast"
        assert np.abs(res.q - ref.q).max() <= TOL_Q


@pytest.mark.parametrize("robot_name", ["paper_a", "arm3"])
def test_sampled_mode_matches_reference(paper_a, arm3, robot_name):
    """Zero-order hold at T_s = 4 h, z by explicit Euler per sample; N not a multiple of 4.

    (With the held sgn(s_i), a sample at which s_i is within rounding of 0 would flip the
    torque by 2 p_hat / g_hat: a discontinuity of the law, not a discrepancy. The settings
    here have no such sample; in continuous mode the RK4 stages smooth such flips out.)
    """
    robot = paper_a if robot_name == "paper_a" else arm3
    plant = robot.plant
    traj = (
        paper_reference_a()
        if robot_name == "paper_a"
        else default_reference(plant.lower_limits, plant.upper_limits)
    )
    ctrl = DecentralizedController(traj)
    q0 = traj.evaluate(0.0)[0] + 0.4
    x0 = _x0(ctrl, q0)
    cfg = SimulationConfig(
        duration=0.20115,
        step=5e-5,
        mode=ControlMode.SAMPLED,
        control_period=2e-4,
        record_every=3,
        state_record_every=7,
        check_every=5,
        progress=False,
    )
    assert cfg.n_steps % cfg.substeps
    ref = run_reference_loop(plant, ctrl, x0, cfg)
    out = fast_loop(plant, ctrl, x0, cfg)
    _compare(ref, out)
    # the torque is held over each sample period (4 steps): record every step to see it
    cfg1 = dataclasses.replace(cfg, duration=0.002, record_every=1)
    tau = fast_loop(plant, ctrl, x0, cfg1).tau[:-1].reshape(-1, 4, plant.n)
    assert np.all(tau == tau[:, :1]) and np.any(tau[1:, 0] != tau[:-1, 0])


def test_sampled_non_finite_torque_is_reported(paper_a):
    ctrl = DecentralizedController(paper_reference_a())
    x0 = _x0(ctrl, np.array([2.0, 2.0]))
    x0[4:] = np.nan
    cfg = SimulationConfig(
        duration=0.01, step=1e-4, mode=ControlMode.SAMPLED, control_period=5e-4, progress=False
    )
    with pytest.raises(SimulationDivergedError) as e_ref:
        run_reference_loop(paper_a.plant, ctrl, x0, cfg)
    with pytest.raises(SimulationDivergedError) as e_fast:
        fast_loop(paper_a.plant, ctrl, x0, cfg)
    r, f = e_ref.value, e_fast.value
    assert (f.time, f.joint, f.quantity) == (r.time, r.joint, r.quantity) == (0.0, r.joint, "tau")
    assert f.partial.t.size == r.partial.t.size == 0


def test_other_controllers_name_the_reference_backend(paper_a):
    from modarm.control.baselines import PDController

    ctrl = PDController(paper_reference_a(), 4.0, 10.0)
    cfg = SimulationConfig(duration=0.01, backend=Backend.FAST, progress=False)
    with pytest.raises(SimulationError, match="REFERENCE"):
        simulate(paper_a.plant, ctrl, [2.0, 2.0], config=cfg)
    cfg = SimulationConfig(
        duration=0.01, mode=ControlMode.SAMPLED, control_period=1e-3, step=1e-4, progress=False
    )
    with pytest.raises(NotImplementedError, match="compiled plant"):
        fast_loop(
            paper_a.plant,
            DecentralizedController(paper_reference_a()),
            _x0(DecentralizedController(paper_reference_a()), np.array([2.0, 2.0])),
            cfg,
            plant_kind=PlantKind.PINOCCHIO,
        )


def test_quintic_reference_matches(arm3):
    """The inline vectorised quintic sampler follows QuinticPointToPoint.evaluate."""
    from modarm.fast.loop import reference_sampler
    from modarm.trajectories import QuinticPointToPoint

    tr = QuinticPointToPoint([0.1, -0.2, 0.3], [0.5, 0.2, -0.1], 0.05)
    t = np.array([-0.01, 0.0, 0.0123, 0.025, 0.05, 0.07])
    got = reference_sampler(tr)(t)
    want = np.array([np.concatenate(tr.evaluate(float(v))) for v in t])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    ctrl = DecentralizedController(tr)
    x0 = _x0(ctrl, np.array([0.2, -0.1, 0.2]))
    cfg = SimulationConfig(duration=0.08, record_every=5, progress=False)
    _compare(run_reference_loop(arm3.plant, ctrl, x0, cfg), fast_loop(arm3.plant, ctrl, x0, cfg))


def test_underflowing_grades_take_the_same_fallback_as_the_reference():
    """Far outside the sets (q = +-50 rad) every Gaussian grade underflows to 0; both paths
    then evaluate xi in the log domain (eq. 10-12) and must still agree."""
    from modarm.robot import load_robot
    from modarm.sim import Backend, SimulationConfig, simulate
    from modarm.trajectories import paper_reference_a

    robot = load_robot(ASSEMBLIES_DIR / "paper_a.yaml")
    runs = {}
    for backend in (Backend.REFERENCE, Backend.FAST):
        cfg = SimulationConfig(duration=0.002, backend=backend, max_error=1e3, max_velocity=1e6)
        ctrl = DecentralizedController(paper_reference_a())
        runs[backend] = simulate(robot.plant, ctrl, [50.0, -50.0], [0.0, 0.0], cfg, robot=robot)
    ref, fast = runs[Backend.REFERENCE], runs[Backend.FAST]
    assert np.abs(ref.q - fast.q).max() <= 1e-9
    assert np.abs(ref.z - fast.z).max() <= 1e-9 * max(np.abs(ref.z).max(), 1.0)
