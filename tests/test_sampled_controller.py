"""``fuzzy_sampled`` (modarm.sampled.controller): the paper's law with the sampled-data design.

Identities (plain path, no compile; the compiled path is checked against this one by the
core's contract check before every run and by the slow test of tests/test_sampled_study.py):

* every element off: the paper's law exactly (torque, d z / dt, z(0): equal to 0);
* the record holds every per-joint number, and the tables are those numbers (K_p = k_1 +
  p_12 / r_i to 1e-12 relative, the floor, the scaled eta);
* the boundary layer: outside |s| <= phi the paper's law with the joint's row; inside,
  u differs from it by exactly (sgn(s) - s g_div / (layer_c p_hat)) p_hat / g_div and the
  theta_p law (29) is 0 (docs/sampled_design.md section 5);
* anti-windup: every d z_i / dt is 0 while |u_i| > tau_max,i, the paper's otherwise;
* T_s -> 0: the tables tend to the paper's (r, P and eta exactly below the paper period,
  layer_c and the floor linearly in T_s);
* the prediction, derived but not implemented, is refused by name.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from modarm.actuation.profile import get_profile
from modarm.control import ControllerParams, DecentralizedController
from modarm.control import law as L
from modarm.control.registry import resolve
from modarm.control.tables import gains_row
from modarm.sampled.controller import SampledFuzzyController, sampled_kernel
from modarm.sampled.local_loop import SampledDesignError
from modarm.sim.experiments import paper_case


@pytest.fixture(scope="module")
def case():
    return paper_case("paper_a")


def _states(ctrl, seed, k=4):
    rng = np.random.default_rng(seed)
    for _ in range(k):
        q = rng.normal(size=ctrl.n)
        qd = rng.normal(size=ctrl.n)
        z = ctrl.initial_state() + 0.5 * rng.normal(size=ctrl.state_size)
        yield rng.uniform(0.0, 10.0), q, qd, z


def test_registered_as_a_plugin_by_name():
    src = resolve("fuzzy_sampled")
    assert src.cls is SampledFuzzyController
    assert "entry point" in src.origin


def test_every_element_off_is_the_paper_law_exactly(case):
    paper = DecentralizedController(case.reference)
    off = SampledFuzzyController(case.reference, case.robot.plant, "hebi", elements="none")
    assert np.array_equal(off.initial_state(), paper.initial_state())
    for row in off.gains():
        assert np.array_equal(row, gains_row(ControllerParams()))
    for t, q, qd, z in _states(paper, 1):
        a, b = paper.evaluate(t, q, qd, z), off.evaluate(t, q, qd, z)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_record_holds_every_per_joint_number_and_the_tables_are_them(case):
    ctrl = SampledFuzzyController(case.reference, case.robot.plant, "hebi")
    rec = ctrl.to_dict()
    assert rec["name"] == "fuzzy_sampled"
    assert rec["profile"]["name"] == "hebi" and rec["bound"] == "segment"
    assert sorted(rec["design"]["options"]["elements"]) == [
        "adaptation_cap",
        "adaptation_scale",
        "anti_windup",
        "boundary_layer",
        "gain_floor",
        "high_gain",
    ]
    nr, mq, _ = ctrl._sizes
    z0 = ctrl.initial_state().reshape(ctrl.n, -1)
    tab = ctrl.tables()
    for i, j in enumerate(rec["design"]["joints"]):
        keys = ("r", "rho", "kp", "kd", "mu_bar", "g_floor", "theta_g0", "eta_scale")
        for key in (*keys, "eta_scale_f", "fhat_gain_max"):
            assert math.isfinite(j[key]), key
        assert j["eta_scale_f"] == min(j["eta_scale"], j["fhat_gain_max"] / 5.0)
        g = tab.gains[i]
        assert g[L.G_R] == j["r"]
        assert g[L.G_K1] + g[L.G_P12] / g[L.G_R] == pytest.approx(j["kp"], rel=1e-12)
        assert g[L.G_K2] + g[L.G_P22] / g[L.G_R] == pytest.approx(j["kd"], rel=1e-12)
        assert g[L.G_PROJECTION] == 1.0 and g[L.G_G_MIN] == j["g_floor"]
        p = ControllerParams()
        assert g[L.G_ETA_F] == pytest.approx(p.eta_f * j["eta_scale_f"], rel=1e-15)
        assert g[L.G_ETA_P] == pytest.approx(p.eta_p * j["eta_scale"], rel=1e-15)
        assert g[L.G_ETA_G] == p.eta_g
        assert tab.layer[i] == j["layer_c"] and tab.limit[i] == j["anti_windup_limit"]
        assert np.all(z0[i, nr : nr + mq] == j["theta_g0"])
        assert np.all(z0[i, :nr] == p.theta0) and np.all(z0[i, nr + mq :] == p.theta0)
        # hebi at 1 kHz: the paper's r exceeds the budget (section 4), so r and rho rose
        assert j["r"] > p.r and j["rho"] == pytest.approx(math.sqrt(j["r"] / 2.0), rel=1e-12)


def _paper_row_law(ctrl, i, q, qd, y, yd, ydd, z):
    """The paper's law (eq. 14, 27-29) with joint i's row: the oracle."""
    tab = ctrl.plain_tables()
    dz = [0.0] * len(z)
    u, s, f_hat, g_hat, p_hat = L.joint_law(
        list(tab.gains[i]), tab.fuzzy, tab.scratch, q, qd, y, yd, ydd, list(z), 0, dz
    )
    g = tab.gains[i]
    g_div = max(g_hat, g[L.G_G_MIN])
    return u, np.array(dz), s, g_hat, g_div, p_hat


def _sampled_joint(ctrl, i, q, qd, y, yd, ydd, z):
    tab = ctrl.plain_tables()
    dz = [0.0] * len(z)
    u = sampled_kernel(tab, i, 0.0, q, qd, y, yd, ydd, list(z), dz)
    return u, np.array(dz)


def test_boundary_layer_identity_inside_and_outside(case):
    ctrl = SampledFuzzyController(case.reference, case.robot.plant, "hebi")
    nr, mq, ms = ctrl._sizes
    tab = ctrl.plain_tables()
    z = ctrl.initial_state()[: ctrl.joint_state_size]
    inside = outside = 0
    for i in range(ctrl.n):
        c = tab.layer[i]
        g = tab.gains[i]
        for e0 in np.linspace(-0.02, 0.02, 9):
            for e1 in (-0.3, -0.01, 0.0, 0.02, 0.4):
                q, qd, y, yd, ydd = 0.3 + e0, 0.1 + e1, 0.3, 0.1, 0.5
                u_p, dz_p, s, g_hat, g_div, p_hat = _paper_row_law(ctrl, i, q, qd, y, yd, ydd, z)
                u, dz = _sampled_joint(ctrl, i, q, qd, y, yd, ydd, z)
                phi = c * p_hat / g_div
                assert p_hat > 0.0 and g_div == pytest.approx(g[L.G_G_MIN], rel=1e-12)
                if abs(s) > phi:
                    outside += 1
                    assert u == pytest.approx(u_p, rel=1e-12, abs=1e-12)
                    np.testing.assert_allclose(dz, dz_p, rtol=1e-12, atol=1e-15)
                else:
                    inside += 1
                    shift = (L.sgn(s) - s / phi) * p_hat / g_div
                    assert u - u_p == pytest.approx(shift, rel=1e-9, abs=1e-12)
                    assert np.all(dz[nr + mq :] == 0.0)  # (29) off inside the layer
                    np.testing.assert_allclose(dz[:nr], dz_p[:nr], rtol=1e-12, atol=1e-15)
    assert inside > 0 and outside > 0


def test_anti_windup_stops_every_adaptation_while_the_command_exceeds_the_limit(case):
    prof = get_profile("hebi").replace(effort_limit=5.0)
    ctrl = SampledFuzzyController(case.reference, case.robot.plant, prof)
    assert list(ctrl.tables().limit) == [5.0, 5.0]
    z = ctrl.initial_state()[: ctrl.joint_state_size]
    seen = set()
    for e0 in np.linspace(-1.0, 1.0, 11):
        u, dz = _sampled_joint(ctrl, 0, 0.2 + e0, 0.0, 0.2, 0.0, 0.0, z)
        if abs(u) > 5.0:
            seen.add("over")
            assert np.all(dz == 0.0)
        else:
            seen.add("under")
            assert np.any(dz != 0.0) or e0 == 0.0
    assert seen == {"over", "under"}


def test_tables_reduce_to_the_paper_as_the_period_goes_to_zero(case):
    """Docs section 6: below the paper period r, P, eta and theta_g(0) are the paper's exactly;
    layer_c and the floor are proportional to T_s (ratio of two periods to 1e-9)."""
    paper = gains_row(ControllerParams())
    made = {}
    for t in (1e-6, 1e-7):
        ctrl = SampledFuzzyController(case.reference, case.robot.plant, "module", period=t, delay=1)
        tab = ctrl.tables()
        for i in range(ctrl.n):
            g = tab.gains[i]
            for k in (L.G_K1, L.G_K2, L.G_P12, L.G_P22, L.G_R, L.G_ETA_F, L.G_ETA_G, L.G_ETA_P):
                assert g[k] == paper[k], k
        assert np.all(ctrl.initial_state() == ControllerParams().theta0)
        made[t] = (tab.layer.copy(), tab.gains[:, L.G_G_MIN].copy())
    np.testing.assert_allclose(made[1e-6][0] / made[1e-7][0], 10.0, rtol=1e-9)
    # the floor: kappa / (m mu_bar), mu_bar = (1 - margin) a_max(k_p T / k_d) / (k_d T) x
    # (1 - layer share): linear in T up to a_max's O(T) argument (1e-4 here)
    np.testing.assert_allclose(made[1e-6][1] / made[1e-7][1], 10.0, rtol=1e-3)


def test_prediction_and_bad_options_are_refused_by_name(case):
    plant = case.robot.plant
    with pytest.raises(SampledDesignError, match="prediction"):
        SampledFuzzyController(case.reference, plant, "hebi", elements="default+prediction")
    with pytest.raises(SampledDesignError, match="boundary_layer"):
        SampledFuzzyController(case.reference, plant, "hebi", elements="boundary_lair")
    with pytest.raises(SampledDesignError, match="control period"):
        SampledFuzzyController(case.reference, plant, "ideal")
    with pytest.raises(SampledDesignError, match="segment"):
        SampledFuzzyController(case.reference, plant, "hebi", bound="whole")
