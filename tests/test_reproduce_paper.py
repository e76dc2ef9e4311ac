"""Section IV of the paper: the claim, the step study, eq. (44), the figures and the table.

The 20 s runs use the FAST backend (numba, :mod:`modarm.sim.compiled`), which is checked here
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
from modarm.decomposition import Decomposition, LocalSplit
from modarm.errors import SimulationDivergedError
from modarm.fuzzy import MembershipKind
from modarm.hinf import hinf_check
from modarm.results.result import SimulationResult
from modarm.sim import DEFAULT_STEP, Backend, SimulationConfig, simulate
from modarm.sim.experiments import COMPARISON, build_controller, paper_case
from modarm.studies.reproduction import BandRun, table_markdown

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


def _decimated(res, every):
    """The run on every ``every``-th record sample (the controller-state record kept)."""
    k = np.arange(0, res.t.size, every)
    arrays = {a: getattr(res, a)[k] for a in ("t", "q", "qd", "tau", "y", "yd", "ydd")}
    return SimulationResult(**arrays, t_z=res.t_z, z=res.z, record=res.record)


@pytest.mark.parametrize("name", CONFIGS)
def test_hinf_inequality_44_on_every_window_and_split(paper_runs, name):
    """Eq. (44) on [0, T], [5, T], [10, T] for the AVERAGE and FROZEN splits (on a 2 kHz
    copy of the 20 kHz record, to keep the suite short; ``modarm reproduce`` uses every
    step). On [5, T] and [10, T] the integrals alone satisfy it, int e'Qe <= rho^2 int |w|^2,
    without the decrease of V; the error stays in the residual set of eq. (43)."""
    case, ctrl, res = paper_runs[name]
    decs = [Decomposition.from_plant(case.robot.plant, s) for s in LocalSplit]
    rep = hinf_check(_decimated(res, 10), ctrl, decs)
    for sp in rep.splits:
        assert [w.t0 for w in sp.windows] == [0.0, 5.0, 10.0]
        for w in sp.windows:
            assert w.t_end == pytest.approx(20.0)
            assert w.holds, (sp.split, w.to_dict())
            assert np.isfinite(w.lhs) and np.isfinite(w.rhs)
        for w in sp.windows[1:]:
            assert w.integrals_alone_hold, (sp.split, w.to_dict())
            assert w.inside_residual_set > 0.9
        # the tracking term is a real part of the left side on [0, T]
        assert sp.windows[0].int_eqe > 1.0
        assert sp.w_l2_half_and_end[1] > sp.w_l2_half_and_end[0]  # |w|_L2[0,T] grows with T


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
    argv = ["reproduce", "--out", str(out), "--duration", "0.3", "--backend", "fast"]
    assert cli_main([*argv, "--jobs", "1", "--no-band"]) == 0
    table = json.loads((out / "table.json").read_text())
    rows = table["rows"]
    assert {(r["config"], r["controller"]) for r in rows} == {
        (c, ch.label) for c in CONFIGS for ch in COMPARISON
    }
    for r in rows:
        assert r["metrics"]["abs_e_at"] == {}  # no check time inside 0.3 s
        assert len(r["metrics"]["peak_tau"]) == 2
    assert table["bands"] == {}
    for c in CONFIGS:
        for fig in ("fig_tracking", "fig_error", "fig_torque", "fig_learned"):
            p = out / c / f"{fig}.png"
            assert p.stat().st_size > 10_000
            assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert (out / c / "fuzzy.npz").exists()
        hinf = json.loads((out / c / "hinf.json").read_text())
        assert set(hinf["splits"]) == {"average", "frozen"}
        html = (out / c / "replay.html").read_text()
        assert html.lstrip().lower().startswith("<!doctype html") or "<html" in html[:200]
        assert "http://" not in html.split("<script")[0] and len(html) > 100_000
    md = (out / "table.md").read_text()
    window = rows[0]["metrics"]["window"]
    assert md.count("| paper_a | fuzzy |") == 2 and f"RMS e [{window[0]:g},{window[1]:g}]" in md
    assert "band: h, h/2, h/4 x membership" in md


def test_reproduce_band_runs(tmp_path):
    """The fuzzy row's band: h, h/2, h/4 x 6 membership variants (0.2 s runs)."""
    out = tmp_path / "band"
    argv = ["reproduce", "--out", str(out), "--duration", "0.2", "--fuzzy-only"]
    assert cli_main([*argv, "--configs", "paper_b", "--jobs", "1"]) == 0
    band = json.loads((out / "table.json").read_text())["bands"]["paper_b"]
    assert len(band) == 18 and all(b["status"] == "ok" for b in band)
    assert sorted({b["divisor"] for b in band}) == [1, 2, 4]
    assert {b["step"] for b in band} == {5e-5, 2.5e-5, 1.25e-5}
    assert {(b["membership"], b["width_factor"]) for b in band} == {
        (k, w) for k in ("gaussian", "triangular") for w in (0.5, 1.0, 2.0)
    }
    assert "prints no numbers" in (out / "table.md").read_text()


def test_table_band_is_min_and_max_with_two_significant_digits():
    rows = [
        {
            "config": "paper_b",
            "controller": "fuzzy",
            "status": "ok",
            "metrics": {
                "max_abs_e": [0.0123456, 0.00098765],
                "rms_e": [0.001, 0.0002],
                "abs_e_at": {"5": [0.0031, 0.0004]},
                "peak_tau": [123.4, 56.7],
            },
        }
    ]
    kind = MembershipKind.GAUSSIAN
    bands = {
        "paper_b": [
            BandRun("paper_b", 1, 5e-5, kind, 1.0, (0.0123456, 0.00098765), "ok"),
            BandRun("paper_b", 2, 2.5e-5, kind, 1.0, (0.0101, 0.00056), "ok"),
            BandRun("paper_b", 4, 1.25e-5, kind, 1.0, (0.0301, 0.0026), "ok"),
            BandRun("paper_b", 4, 1.25e-5, kind, 2.0, None, "diverged: x"),
        ]
    }
    md = table_markdown(rows, bands)
    assert "| paper_b | fuzzy | 1 | 0.012 | 0.01 .. 0.03 |" in md
    assert "| paper_b | fuzzy | 2 | 0.00099 | 0.00056 .. 0.0026 |" in md
    assert "| 1.2e+02 | ok |" in md


@pytest.mark.slow
@pytest.mark.parametrize("name", CONFIGS)
def test_paper_claim_reference_backend(name):
    """The claim with the plain-Python reference loop (2 to 5 CPU minutes per configuration).
    Bound, stated: the paper's claim, max |e| over [5, 20] s below 0.05 rad (section IV)."""
    _, _, res = _run(name, backend=Backend.REFERENCE)
    assert max(res.metrics()["max_abs_e"]) < 0.05


@pytest.mark.slow
@pytest.mark.parametrize("name", CONFIGS)
def test_long_run_drift_and_robust_modification(name):
    """100 s at 1e-4 s: the paper's laws leave the trajectory (theta_p grows, g_hat drifts
    down); with g_hat >= 0.5 and a 0.02 dead zone on the theta_p law the run stays on it.

    Bounds, each stated: the divergence comes after the paper's own 20 s run (its claim holds
    there) and before the end of this 100 s run; "left the trajectory" is |e| > 10 x the
    paper's 0.05 rad claim after 10 s; law (29) is non-negative, so theta_p never decreases
    (to round-off); "grows" is more than 5 x its start; the modification keeps the paper's
    claim (< 0.05 rad) over the last 10 s. Measured at commit a2db72b: divergence at 45.4 s
    (paper_a) and 37.4 s (paper_b), |e| 5.4 and 6.1 rad, theta_p 53 x its start, the
    modification 8.1 and 6.1 mrad."""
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
