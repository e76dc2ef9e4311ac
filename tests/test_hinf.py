"""The paper's guarantees on a saved run: theta* (eq. 16-18) attains the LP optimum, every
term of eq. (44) recomputed independently, eq. (43), and the attenuation study's gain at the
paper's rho equals the one of the reproduce run.

Short runs (0.5 s of paper_b through the CLI); the 20 s figures are in
tests/test_reproduce_paper.py and in the issue-14 note.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.integrate import trapezoid
from scipy.optimize import linprog

from modarm.cli import main as cli_main
from modarm.control import ControllerParams
from modarm.decomposition import Decomposition, LocalSplit, minimax_fit
from modarm.hinf import OMEGA_FACTOR, hinf_check
from modarm.hinf.run import check_config
from modarm.results.result import SimulationResult
from modarm.sim.experiments import COMPARISON, build_controller, paper_case
from modarm.studies.attenuation import scaling_exponent

CONFIG = "paper_b"
DURATION = 0.5


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """``modarm reproduce`` on 0.5 s of paper_b (fuzzy only, no band)."""
    out = tmp_path_factory.mktemp("repro")
    argv = ["reproduce", "--out", str(out), "--duration", str(DURATION), "--fuzzy-only"]
    argv += ["--no-band", "--configs", CONFIG, "--jobs", "1"]
    assert cli_main(argv) == 0
    d = out / CONFIG
    case = paper_case(CONFIG)
    return {
        "dir": d,
        "case": case,
        "controller": build_controller(COMPARISON[0], case),
        "result": SimulationResult.load(d / "fuzzy"),
        "hinf": json.loads((d / "hinf.json").read_text()),
    }


# --- theta*: the LP optimum --------------------------------------------------------------


def _lp_optimum(x, y, bound):
    """min tau s.t. |X (a - b) - y| <= tau, 0 <= a, b <= bound: the split-variable form of
    eq. (16)-(18) solved by the interior-point method (not the code's formulation)."""
    t, n = x.shape
    c = np.concatenate([np.zeros(2 * n), [1.0]])
    ones = np.ones((t, 1))
    a_ub = np.vstack([np.hstack([x, -x, -ones]), np.hstack([-x, x, -ones])])
    b_ub = np.concatenate([y, -y])
    bounds = [(0.0, bound)] * (2 * n) + [(0.0, None)]
    res = linprog(c, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs-ipm")
    assert res.status == 0, res.message
    return res.fun


def test_minimax_of_a_constant_is_the_midrange():
    """Closed form: one constant basis function, theta* = (max + min) / 2."""
    y = np.random.default_rng(0).uniform(-3.0, 5.0, 200)
    theta = minimax_fit(np.ones((200, 1)), y)
    assert theta[0] == pytest.approx(0.5 * (y.max() + y.min()), abs=1e-7)


def test_minimax_theta_attains_the_lp_optimum_on_its_samples(reproduced):
    """For f, g and p of both joints: sup |X theta* - y| on the LP samples equals the LP
    optimum of an independent formulation, and theta* lies in Omega."""
    res, ctrl, case = reproduced["result"], reproduced["controller"], reproduced["case"]
    star = reproduced["hinf"]["splits"]["average"]["theta_star"]
    dec = Decomposition.from_plant(case.robot.plant, LocalSplit.AVERAGE)
    jc = ctrl.joints[0]
    idx = np.arange(0, res.t.size, 100)  # THETA_STRIDE
    assert star["fit_samples"] == idx.size
    q, qd = res.q[idx], res.qd[idx]
    p12, p22 = ctrl.params.s_gains
    s = p12 * res.e[idx] + p22 * res.ed[idx]
    d = star["interconnection_strength"]
    for i, sub in enumerate(dec.subsystems):
        cases = {
            "f": (
                jc.basis_f.xi_batch(np.column_stack([q[:, i], qd[:, i]])),
                sub.f(q[:, i], qd[:, i]),
            ),
            "g": (jc.basis_g.xi_batch(q[:, i]), sub.g(q[:, i])),
            "p": (
                jc.basis_p.xi_batch(np.abs(s[:, i])),
                2 * d * (1 + np.abs(s[:, i]) + s[:, i] ** 2),
            ),
        }
        for key, (x, y) in cases.items():
            theta = np.array(star[f"theta_{key}"][i])
            bound = OMEGA_FACTOR * np.abs(y).max()
            assert np.abs(theta).max() <= bound * (1 + 1e-9) + 1e-12
            sup = np.abs(x @ theta - y).max()
            opt = _lp_optimum(x, y, bound)
            assert sup == pytest.approx(star[f"sup_{key}"][i], rel=1e-9, abs=1e-12)
            assert abs(sup - opt) <= 1e-6 * max(1.0, abs(opt)), (key, i, sup, opt)


# --- eq. (44): every term from the saved run -----------------------------------------------


def _w_oracle(res, ctrl, dec, star):
    """w_i = |w_i1| + |w_i2| of eq. (19)-(21) from the paper's formulas (the controller's
    basis vectors, the decomposition's f_i and g_i)."""
    jc = ctrl.joints[0]
    p12, p22 = ctrl.params.s_gains
    n = res.n
    w = np.zeros((res.t.size, n))
    d = star["interconnection_strength"]
    for i, sub in enumerate(dec.subsystems):
        th_f, th_g, th_p = (np.array(star[f"theta_{k}"][i]) for k in "fgp")
        qi, qdi, ui = res.q[:, i], res.qd[:, i], res.tau[:, i]
        s = p12 * (qi - res.y[:, i]) + p22 * (qdi - res.yd[:, i])
        f_hat = jc.basis_f.xi_batch(np.column_stack([qi, qdi])) @ th_f
        g_hat = jc.basis_g.xi_batch(qi[:, None]) @ th_g
        p_hat = jc.basis_p.xi_batch(np.abs(s)[:, None]) @ th_p
        w1 = (sub.f(qi, qdi) - f_hat) + (sub.g(qi) - g_hat) * ui  # (19)
        w2 = n * d * (1 + np.abs(s) + s * s) - p_hat  # (18), (20)
        w[:, i] = np.abs(w1) + np.abs(w2)  # (21)
    return w


def _v_oracle(res, ctrl, star, k):
    """V of eq. (31) at controller-state sample k."""
    prm = ctrl.params
    p = prm.p
    jc = ctrl.joints[0]
    t = res.t_z[k]
    j = int(np.argmin(np.abs(res.t - t)))
    v = 0.0
    for i in range(res.n):
        e = np.array([res.e[j, i], res.ed[j, i]])
        z = res.z[k, ctrl.joint_slice(i)]
        v += e @ p @ e / 2
        v += np.sum((np.array(star["theta_f"][i]) - z[jc.slice_f]) ** 2) / (2 * prm.eta_f)
        v += np.sum((np.array(star["theta_g"][i]) - z[jc.slice_g]) ** 2) / (2 * prm.eta_g)
        v += np.sum((np.array(star["theta_p"][i]) - z[jc.slice_p]) ** 2) / (2 * prm.eta_p)
    return v


@pytest.mark.parametrize("split", ["average", "frozen"])
def test_every_term_of_44_recomputed_from_the_saved_run(reproduced, split):
    res, ctrl, case = reproduced["result"], reproduced["controller"], reproduced["case"]
    sp = reproduced["hinf"]["splits"][split]
    win = sp["windows"][0]
    assert win["t0"] == 0.0 and win["T"] == pytest.approx(DURATION)
    dec = Decomposition.from_plant(case.robot.plant, LocalSplit(split))
    w = _w_oracle(res, ctrl, dec, sp["theta_star"])
    qm = np.asarray(ctrl.params.q)
    eqe = sum(
        qm[0, 0] * res.e[:, i] ** 2
        + 2 * qm[0, 1] * res.e[:, i] * res.ed[:, i]
        + qm[1, 1] * res.ed[:, i] ** 2
        for i in range(res.n)
    )
    rho = ctrl.params.rho
    int_eqe = trapezoid(eqe, res.t)
    int_w2 = trapezoid((w**2).sum(axis=1), res.t)
    two_v0 = 2 * _v_oracle(res, ctrl, sp["theta_star"], 0)
    two_vt = 2 * _v_oracle(res, ctrl, sp["theta_star"], -1)
    assert win["int_eQe"] == pytest.approx(int_eqe, rel=1e-9)
    assert win["int_w2"] == pytest.approx(int_w2, rel=1e-9)
    assert win["rho2_int_w2"] == pytest.approx(rho**2 * int_w2, rel=1e-9)
    assert win["2V(t0)"] == pytest.approx(two_v0, rel=1e-9)
    assert win["2V(T)"] == pytest.approx(two_vt, rel=1e-9)
    assert win["lhs"] == pytest.approx(two_vt + int_eqe, rel=1e-9)
    assert win["rhs"] == pytest.approx(two_v0 + rho**2 * int_w2, rel=1e-9)
    assert win["holds"] == (two_v0 + rho**2 * int_w2 >= two_vt + int_eqe)
    # eq. (43): fraction of the time inside |e| <= rho |w| / sqrt(lambda_min(Q))
    e_norm = np.sqrt((res.e**2 + res.ed**2).sum(axis=1))
    inside = (e_norm <= rho * np.sqrt((w**2).sum(axis=1)) / np.sqrt(10.0)).astype(float)
    assert win["inside_residual_set"] == pytest.approx(
        trapezoid(inside, res.t) / DURATION, abs=1e-3
    )
    # Assumption 3 and the gain
    assert sp["assumption3"]["w_l2_norm_0_to_T"] == pytest.approx(np.sqrt(int_w2), rel=1e-9)
    assert win["l2_gain"]["gain"] == pytest.approx(np.sqrt(int_eqe / int_w2), rel=1e-9)


def test_window_terms_on_a_later_start(reproduced):
    """[t0, T] with t0 = 0.25 s: the integrals restricted to the window, V at t0."""
    res, ctrl, case = reproduced["result"], reproduced["controller"], reproduced["case"]
    dec = Decomposition.from_plant(case.robot.plant, LocalSplit.AVERAGE)
    rep = hinf_check(res, ctrl, [dec], window_starts=(0.0, 0.25))
    full, late = rep.splits[0].windows
    sel = res.t >= 0.25 - 1e-12
    qm = np.asarray(ctrl.params.q)
    eqe = qm[0, 0] * (res.e**2).sum(axis=1) + qm[1, 1] * (res.ed**2).sum(axis=1)
    assert late.int_eqe == pytest.approx(trapezoid(eqe[sel], res.t[sel]), rel=1e-9)
    assert late.v_end == full.v_end
    assert late.two_v_t0 < full.two_v_t0  # V decreased over the first quarter second
    star = rep.splits[0].theta.to_dict()
    kz = int(np.argmin(np.abs(res.t_z - 0.25)))
    assert late.two_v_t0 == pytest.approx(2 * _v_oracle(res, ctrl, star, kz), rel=1e-9)


# --- rho as attenuation level --------------------------------------------------------------


def test_attenuation_gain_at_the_paper_rho_equals_the_reproduce_run(reproduced, tmp_path):
    argv = ["study", "attenuation", "--out", str(tmp_path), "--duration", str(DURATION)]
    argv += ["--rho", "0.05", "--configs", CONFIG, "--jobs", "1"]
    assert cli_main(argv) == 0
    data = json.loads((tmp_path / "attenuation.json").read_text())
    (point,) = data["points"]
    assert point["rho"] == 0.05 and point["config"] == CONFIG and point["split"] == "average"
    repro = reproduced["hinf"]["splits"]["average"]["windows"]
    assert len(point["windows"]) == len(repro) == 1
    for a, b in zip(point["windows"], repro, strict=True):
        assert a["gain"] == b["l2_gain"]["gain"]
        assert a["e_norm_Q"] == b["l2_gain"]["e_norm_Q"]
        assert a["w_norm"] == b["l2_gain"]["w_norm"]
    assert (tmp_path / "fig_attenuation.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| paper_b | 0.05 |" in (tmp_path / "attenuation.md").read_text()


def test_attenuation_step_scales_with_r():
    """h lambda_fast ~ h / r stays at or below the paper's: k = ceil(0.005 / r) steps per
    record sample, the record on the 5e-5 s grid."""
    paper = check_config(ControllerParams(), 20.0)
    assert (paper.step, paper.record_every, paper.state_record_every) == (5e-5, 1, 10)
    small = check_config(ControllerParams(rho=0.02), 20.0)  # r = 8e-4, 0.005 / r = 6.25
    assert small.record_every == 7 and small.step == pytest.approx(5e-5 / 7)
    assert small.step * small.record_every == pytest.approx(5e-5)
    assert check_config(ControllerParams(rho=0.2), 20.0).step == 5e-5


def test_scaling_exponent_of_a_power_law():
    rhos = [0.02, 0.05, 0.1, 0.2]
    assert scaling_exponent(rhos, [3.0 * r**2 for r in rhos]) == pytest.approx(2.0)
    assert scaling_exponent([0.05], [0.1]) is None


def test_study_rejects_a_non_positive_rho(tmp_path, capsys):
    argv = ["study", "attenuation", "--out", str(tmp_path), "--rho", "0", "0.05"]
    assert cli_main(argv) == 2
    assert "--rho" in capsys.readouterr().err
