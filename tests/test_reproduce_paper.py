"""Section IV of the paper: the claim, the step study, eq. (44), the figures and the table.

The 20 s runs use the FAST backend (numba, :mod:`modarm.fast`), which is checked here
against the REFERENCE loop on the first seconds of both configurations (to 1e-9 rad)
and in full by the slow-marked :func:`test_paper_claim_reference_backend`.

Step: h = DEFAULT_STEP = 5e-5 s (20 kHz). The loop is stiff (u_a = -s/r, r = 0.005):
RK4 at h = 2e-4 s leaves the trajectory before 20 s on both configurations
(:func:`test_coarse_step_is_unstable`); h = 1e-4 s is stable but halving it moves
paper_b joint 2's max |e| over [5, 20] s from 2.6e-3 to 1.0e-3 rad (more than the
1e-3 rad allowed); halving 5e-5 s changes it by less than 10 % or 1e-3 rad on every
joint (:func:`test_step_convergence`).
"""

import json

import numpy as np
import pytest

from modarm.cli import main as cli_main
from modarm.control import ControllerParams, RobustModification
from modarm.decomposition import Decomposition
from modarm.errors import SimulationDivergedError
from modarm.hinf import hinf_check
from modarm.sim import DEFAULT_STEP, Backend, SimulationConfig, simulate
from modarm.sim.experiments import COMPARISON, build_controller, paper_case

CONFIGS = ("paper_a", "paper_b")
FUZZY = COMPARISON[0]


def _run(name, step=DEFAULT_STEP, duration=20.0, backend=Backend.FAST):
    case = paper_case(name)
    ctrl = build_controller(FUZZY, case)
    cfg = SimulationConfig(duration=duration, step=step, backend=backend)
    return case, ctrl, simulate(case.robot.plant, ctrl, case.q0, case.qd0, cfg, robot=case.robot)


@pytest.fixture(scope="module")
def paper_runs():
    return {name: _run(name) for name in CONFIGS}


@pytest.mark.parametrize("name", CONFIGS)
def test_paper_claim_trajectories_overlap_after_a_few_seconds(paper_runs, name):
    """max |e_i| over [5, 20] s < 0.05 rad for every joint, unmodified paper controller,
    q(0) = [2, 2], qd(0) = 0."""
    _, ctrl, res = paper_runs[name]
    assert not ctrl.params.robust.active
    assert res.q[0].tolist() == [2.0, 2.0] and res.qd[0].tolist() == [0.0, 0.0]
    m = res.metrics()
    assert max(m["max_abs_e"]) < 0.05, m
    # and the initial error was large: the controller did the work
    assert np.abs(res.e[0]).min() > 1.0


@pytest.mark.parametrize("name", CONFIGS)
def test_fast_backend_reproduces_reference(paper_runs, name):
    _, _, fast = paper_runs[name]
    _, _, ref = _run(name, duration=0.5, backend=Backend.REFERENCE)
    k = ref.t.size
    np.testing.assert_array_equal(fast.t[:k], ref.t)
    assert np.abs(fast.q[:k] - ref.q).max() < 1e-9
    assert np.abs(fast.z[: ref.z.shape[0]] - ref.z).max() < 1e-9


@pytest.mark.parametrize("name", CONFIGS)
def test_step_convergence(paper_runs, name):
    """Halving h = 5e-5 s changes max |e| over [5, 20] s by < max(10 %, 1e-3 rad)."""
    assert DEFAULT_STEP == 5e-5
    _, _, coarse = paper_runs[name]
    _, _, fine = _run(name, step=DEFAULT_STEP / 2)
    a = np.array(coarse.metrics()["max_abs_e"])
    b = np.array(fine.metrics()["max_abs_e"])
    assert np.all(np.abs(a - b) < np.maximum(0.1 * b, 1e-3)), (a, b)


@pytest.mark.parametrize("name", CONFIGS)
def test_coarse_step_is_unstable(name):
    """Why not 5 kHz: RK4 at h = 2e-4 s leaves the trajectory within 20 s."""
    with pytest.raises(SimulationDivergedError):
        _run(name, step=2e-4)


@pytest.mark.parametrize("name", CONFIGS)
def test_hinf_inequality_44_holds_along_the_run(paper_runs, name):
    case, ctrl, res = paper_runs[name]
    dec = Decomposition.from_plant(case.robot.plant)
    rep = hinf_check(res, case.robot.plant, ctrl, dec, stride=5)  # 5 ms samples
    assert rep.t[-1] == pytest.approx(20.0)
    # both sides are finite, and 2V(T) + int e'Qe <= 2V(0) + rho^2 int |w|^2 at every T
    assert np.all(np.isfinite(rep.lhs)) and np.all(np.isfinite(rep.rhs))
    assert rep.holds, rep.to_dict()
    assert rep.margin[-1] > 0.0
    # the inequality is not vacuous: the tracking term is a real part of the left side
    assert rep.lhs[-1] - 2 * rep.v[-1] > 1.0


@pytest.mark.parametrize("name", CONFIGS)
def test_fuzzy_systems_barely_move_in_20_s(paper_runs, name):
    """Observation of the issue: the tracking comes from the high-gain and switching
    terms; g_hat stays near its initial 1 while the true g_i is 1.6 .. 12."""
    case, ctrl, res = paper_runs[name]
    _, g_hat = ctrl.fuzzy_estimates(res.q[-1:], res.qd[-1:], res.z[-1:])
    assert np.all(np.abs(g_hat - 1.0) < 0.2)
    dec = Decomposition.from_plant(case.robot.plant)
    g_true = np.array([s.g(res.q[-1, i]) for i, s in enumerate(dec.subsystems)])
    assert np.all(np.abs(g_true - g_hat[0]) > 0.5)


def test_reproduce_command_writes_figures_and_table(tmp_path):
    out = tmp_path / "repro"
    rc = cli_main(
        ["reproduce", "--out", str(out), "--duration", "0.3", "--backend", "fast", "--jobs", "1"]
    )
    assert rc == 0
    rows = json.loads((out / "table.json").read_text())
    assert {(r["config"], r["controller"]) for r in rows} == {
        (c, ch.label) for c in CONFIGS for ch in COMPARISON
    }
    for r in rows:
        assert r["metrics"]["abs_e_at"] == {} and r["metrics"]["max_abs_e"] is None
        assert len(r["metrics"]["peak_tau"]) == 2
    for c in CONFIGS:
        for fig in ("fig_tracking", "fig_error", "fig_torque", "fig_learned"):
            p = out / c / f"{fig}.png"
            assert p.stat().st_size > 10_000
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (out / c / "fuzzy.npz").exists() and (out / c / "hinf.json").exists()
        html = (out / c / "replay.html").read_text()
        assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200]
        assert "http://" not in html.split("<script")[0] and len(html) > 100_000
    md = (out / "table.md").read_text()
    assert md.count("| paper_a | fuzzy |") == 2 and "RMS e [5,20]" in md


@pytest.mark.slow
@pytest.mark.parametrize("name", CONFIGS)
def test_paper_claim_reference_backend(name):
    """The claim with the plain-Python reference loop (about 80 s per configuration)."""
    _, _, res = _run(name, backend=Backend.REFERENCE)
    assert max(res.metrics()["max_abs_e"]) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name", CONFIGS)
def test_long_run_drift_and_robust_modification(name):
    """100 s at 1e-4 s: the paper's laws leave the trajectory (theta_p grows, g_hat drifts
    down); with g_hat >= 0.5 and a 0.02 dead zone on the theta_p law the run stays on it."""
    case = paper_case(name)
    cfg = SimulationConfig(duration=100.0, step=1e-4, backend=Backend.FAST)
    paper = build_controller(FUZZY, case)
    with pytest.raises(SimulationDivergedError) as info:
        simulate(case.robot.plant, paper, case.q0, case.qd0, cfg)
    part = info.value.partial
    assert 20.0 < info.value.time < 100.0
    late = part.t > 10.0
    assert np.abs(part.e[late]).max() > 0.5
    jc = paper.joints[0]
    theta_p = np.concatenate(
        [part.z[:, paper.joint_slice(i)][:, jc.slice_p] for i in range(2)], axis=1
    ).sum(axis=1)
    # law (29) is non-negative: theta_p only grows, here to many times its initial 14
    assert np.all(np.diff(theta_p) >= -1e-9)
    assert theta_p[-1] > 5 * theta_p[0]
    robust = build_controller(
        FUZZY, case, ControllerParams(robust=RobustModification.recommended())
    )
    res = simulate(case.robot.plant, robust, case.q0, case.qd0, cfg)
    assert np.abs(res.e[res.t > 90.0]).max() < 0.05
