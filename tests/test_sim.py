"""Simulator: RK4 against closed forms, sampled-data mode, divergence, records, backends."""

import hashlib
import json

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.control import (
    ComputedTorqueController,
    DecentralizedController,
    PDController,
)
from modarm.control.trajectories import (
    QuinticPointToPoint,
    SumOfSines,
    default_reference,
    paper_reference_a,
    paper_reference_b,
)
from modarm.errors import SimulationDivergedError, SimulationError
from modarm.results.result import SimulationResult
from modarm.sim import ControlMode, SimulationConfig, simulate
from modarm.util.paths import ASSEMBLIES_DIR


@pytest.fixture(scope="module")
def paper_a():
    return load_robot(ASSEMBLIES_DIR / "paper_a.yaml")


def _ct_error_closed_form(t, e0, kp, kd):
    """e'' + kd e' + kp e = 0, e(0) = e0, e'(0) = 0 (reference starts at rest offset)."""
    l1, l2 = np.roots([1.0, kd, kp])
    a = -l2 * e0 / (l1 - l2)
    b = l1 * e0 / (l1 - l2)
    return a * np.exp(l1 * t) + b * np.exp(l2 * t)


def test_rk4_on_exact_linearised_loop_matches_closed_form(paper_a):
    """Computed torque with the exact model makes e'' + Kd e' + Kp e = 0 exactly, so the
    simulated error must follow the closed form; RK4's error is 4th order in h."""
    ref = QuinticPointToPoint([0.3, -0.2], [0.3, -0.2], 1.0)  # constant reference
    ct = ComputedTorqueController(ref, paper_a.plant, 4.0, 10.0)
    errs = []
    for h in (2e-2, 1e-2):
        res = simulate(paper_a.plant, ct, [1.0, 0.5], None, SimulationConfig(duration=2.0, step=h))
        exact = np.stack([_ct_error_closed_form(res.t, e, 4.0, 10.0) for e in (0.7, 0.7)], 1)
        errs.append(np.abs(res.e - exact).max())
    assert errs[1] < 1e-6
    assert 10.0 < errs[0] / errs[1] < 22.0  # 2^4 = 16


def test_sampled_mode_holds_torque_and_converges_to_continuous(paper_a):
    ref = paper_reference_a()
    ct = ComputedTorqueController(ref, paper_a.plant, 4.0, 10.0)
    cont = simulate(paper_a.plant, ct, [2.0, 2.0], None, SimulationConfig(duration=1.0, step=1e-3))
    devs = []
    for ts in (1e-2, 5e-3):
        cfg = SimulationConfig(duration=1.0, step=1e-3, mode=ControlMode.SAMPLED, control_period=ts)
        smp = simulate(paper_a.plant, ct, [2.0, 2.0], None, cfg)
        # zero-order hold: the torque is constant within each sample period
        per = int(round(ts / 1e-3))
        blocks = smp.tau[: (smp.tau.shape[0] - 1) // per * per].reshape(-1, per, 2)
        assert np.all(blocks == blocks[:, :1, :])
        devs.append(np.abs(smp.q - cont.q).max())
    # first order in the sample period
    assert devs[1] < devs[0] and 1.5 < devs[0] / devs[1] < 2.5


def test_sampled_mode_updates_adaptive_state_by_euler(paper_a):
    ref = paper_reference_a()
    ctrl = DecentralizedController(ref)
    cfg = SimulationConfig(
        duration=2e-3,
        step=1e-4,
        mode=ControlMode.SAMPLED,
        control_period=1e-3,
        state_record_rate=1e3,
    )
    res = simulate(paper_a.plant, ctrl, [2.0, 2.0], None, cfg)
    _, zdot0 = ctrl.evaluate(0.0, np.array([2.0, 2.0]), np.zeros(2), ctrl.initial_state())
    np.testing.assert_allclose(res.z[1], ctrl.initial_state() + 1e-3 * zdot0, rtol=1e-14)


def test_too_large_step_diverges_with_joint_and_time(paper_a):
    """RK4 at 500 Hz is outside the stability region of the stiff fuzzy loop."""
    ctrl = DecentralizedController(paper_reference_a())
    with pytest.raises(SimulationDivergedError) as info:
        simulate(paper_a.plant, ctrl, [2.0, 2.0], None, SimulationConfig(duration=2.0, step=2e-3))
    err = info.value
    assert err.joint in paper_a.plant.joint_names
    assert 0.0 < err.time < 2.0
    assert f"t = {err.time:.4f} s" in str(err) and err.joint in str(err)
    assert isinstance(err.partial, SimulationResult) and err.partial.t[-1] <= err.time


def test_error_bound_names_the_joint(paper_a):
    pd = PDController(paper_reference_b(), 4.0, 10.0)  # weak PD: gravity pulls joint 1 away
    cfg = SimulationConfig(duration=2.0, step=1e-3, max_error=0.5, check_every=1)
    with pytest.raises(SimulationDivergedError) as info:
        simulate(paper_a.plant, pd, paper_reference_b().evaluate(0.0)[0], None, cfg)
    err = info.value
    assert err.quantity == "q"
    e = np.abs(err.partial.e[-1])
    assert e.max() <= 0.5 + 1e-12  # stopped at the first step beyond the bound
    assert err.joint == paper_a.plant.joint_names[int(np.argmax(e))]


def test_results_roundtrip_and_record(paper_a, tmp_path):
    ctrl = DecentralizedController(paper_reference_a())
    res = simulate(
        paper_a.plant,
        ctrl,
        [2.0, 2.0],
        None,
        SimulationConfig(duration=0.05, step=1e-4, seed=42),
        robot=paper_a,
    )
    npz, js = res.save(tmp_path / "run")
    back = SimulationResult.load(npz)
    for k in ("t", "q", "qd", "tau", "t_z", "z", "y"):
        np.testing.assert_array_equal(getattr(back, k), getattr(res, k))
    rec = json.loads(js.read_text())
    sha = hashlib.sha256((ASSEMBLIES_DIR / "paper_a.yaml").read_bytes()).hexdigest()
    assert rec["assembly"]["sha256"] == sha
    assert rec["seed"] == 42
    assert rec["controller"]["params"]["eta_p"] == 100.0
    assert rec["simulation"]["step"] == 1e-4
    assert set(rec["versions"]) >= {"modarm", "pin", "numpy", "scipy"}
    assert rec["q0"] == [2.0, 2.0]


def test_model_the_compiled_plant_cannot_run_falls_back_with_a_note(paper_a, monkeypatch, capsys):
    from modarm.plant import aba

    def refuse(model):
        raise aba.UnsupportedJointError("test: no compiled plant")

    monkeypatch.setattr(aba, "compile_model", refuse)
    ctrl = DecentralizedController(paper_reference_a())
    res = simulate(paper_a.plant, ctrl, [2.0, 2.0], None, SimulationConfig(duration=0.002))
    assert res.t[-1] == pytest.approx(0.002)
    assert "plain-Python path: test: no compiled plant" in capsys.readouterr().err


def test_bad_settings():
    with pytest.raises(SimulationError, match="integer multiple"):
        SimulationConfig(mode=ControlMode.SAMPLED, control_period=2.5e-4, step=1e-4)
    with pytest.raises(SimulationError, match="step"):
        SimulationConfig(duration=1.0, step=0.0)


# --- trajectories --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "traj",
    [
        paper_reference_a(),
        paper_reference_b(),
        SumOfSines([[0.3, 0.1]], [[1.3, 4.0]], [[0.2, 0.0]], [0.5]),
        QuinticPointToPoint([0.0, 1.0], [1.0, -0.5], 2.0),
    ],
)
def test_trajectory_derivatives_by_finite_differences(traj):
    dt = 1e-5
    for t in np.linspace(0.05, 1.9, 13):
        y0, yd0, ydd0 = traj.evaluate(t)
        yp, ydp, _ = traj.evaluate(t + dt)
        ym, ydm, _ = traj.evaluate(t - dt)
        np.testing.assert_allclose((yp - ym) / (2 * dt), yd0, atol=1e-7)
        np.testing.assert_allclose((ydp - ydm) / (2 * dt), ydd0, atol=1e-6)
    ys, yds, ydds = traj.sample([0.3, 0.7])
    np.testing.assert_allclose(ys[1], traj.evaluate(0.7)[0], atol=1e-15)


def test_paper_references_are_the_papers():
    t = 0.83
    ya = paper_reference_a().evaluate(t)[0]
    np.testing.assert_allclose(
        ya,
        [0.5 * np.cos(t) + 0.2 * np.sin(3 * t), 0.3 * np.cos(3 * t) - 0.5 * np.sin(2 * t)],
        atol=1e-15,
    )
    yb = paper_reference_b().evaluate(t)[0]
    np.testing.assert_allclose(
        yb,
        [0.2 * np.sin(3 * t) + 0.1 * np.cos(4 * t), 0.3 * np.sin(2 * t) + 0.2 * np.cos(t)],
        atol=1e-15,
    )


def test_quintic_endpoints():
    tr = QuinticPointToPoint([0.0, 1.0], [1.0, -0.5], 2.0)
    for t, y in ((0.0, [0.0, 1.0]), (1.0, [0.5, 0.25]), (2.0, [1.0, -0.5]), (5.0, [1.0, -0.5])):
        np.testing.assert_allclose(tr.evaluate(t)[0], y, atol=1e-15)
    np.testing.assert_array_equal(tr.evaluate(2.0)[1], 0.0)


@pytest.mark.parametrize(
    "name", ["arm3_spatial", "arm4", "arm6_anthropomorphic", "arm7_redundant", "paper_a"]
)
def test_default_reference_stays_within_limits(name):
    plant = load_robot(ASSEMBLIES_DIR / f"{name}.yaml").plant
    ref = default_reference(plant.lower_limits, plant.upper_limits)
    lo, hi = ref.bounds()
    lim_lo = np.where(np.isfinite(plant.lower_limits), plant.lower_limits, -np.pi)
    lim_hi = np.where(np.isfinite(plant.upper_limits), plant.upper_limits, np.pi)
    assert np.all(lo >= lim_lo) and np.all(hi <= lim_hi)
    assert np.all(hi - lo > 0.0)
    y = ref.sample(np.linspace(0, 60, 3001))[0]
    assert np.all(y >= lo - 1e-12) and np.all(y <= hi + 1e-12)


def test_simulate_command(tmp_path, capsys):
    from modarm.cli import main as cli_main

    stem = tmp_path / "run"
    rc = cli_main(
        [
            "simulate",
            str(ASSEMBLIES_DIR / "paper_b.yaml"),
            "--duration",
            "0.05",
            "--controller",
            "pd",
            "--gains",
            "fair",
            "--step",
            "1e-4",
            "-o",
            str(stem),
        ]
    )
    assert rc == 0
    back = SimulationResult.load(stem)
    assert back.record["controller"]["kp"] == pytest.approx([254.0, 254.0])  # per joint
    assert back.q[0].tolist() == [2.0, 2.0]  # the paper's q(0) for the paper files
    rc = cli_main(["simulate", str(ASSEMBLIES_DIR / "arm4.yaml"), "--trajectory", "paper_a"])
    assert rc == 2
    assert "paper references need 2 joints" in capsys.readouterr().err
