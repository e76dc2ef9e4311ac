"""The deployment study (modarm.sampled.deploy, ``modarm study deploy``): its suite, the drive
a design is made for, and the table's bars.

* a plugin whose constructor takes ``drive`` gets the run's actuator profile from the
  composition (``modarm simulate --profile hebi --controller fuzzy_sampled``): the same
  design as naming the profile; a continuous-time run without one is refused by name;
* a suite controller's ``profiles:`` patterns restrict the cells it runs in (and one that
  matches no profile is an error naming the entry);
* the shipped suite: every assembly x (3 drives x 5 controllers + 3 continuous-time runs);
* the bars of a row, on hand-made entries (each decided by its own definition);
* kappa_m of an assembly over its cell's reference against an independent computation (the
  generalised eigenvalues of (diag(m), M(q)) by scipy, M by Pinocchio's CRBA), and the mark of a
  row beyond kappa_bar.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from modarm.actuation.profile import get_profile
from modarm.errors import SuiteError
from modarm.sampled import deploy
from modarm.sampled.local_loop import SampledDesignError
from modarm.sim.composition import RunOptions, compose_run
from modarm.sim.experiments import paper_case


@pytest.fixture(scope="module")
def paper_a():
    return paper_case("paper_a").robot


def _composed(robot, profile, params=()):
    opts = RunOptions(
        controller="fuzzy_sampled", controller_params=params, profile=profile, duration=1.0
    )
    return compose_run(robot, opts, source="paper_a").controller


def test_the_design_is_for_the_drive_it_runs_on(paper_a):
    hebi = get_profile("hebi")
    run = _composed(paper_a, hebi)
    named = _composed(paper_a, get_profile("ideal"), (("profile", "hebi"),))
    assert run.profile == hebi == named.profile
    assert np.array_equal(run.gains(), named.gains())
    module = get_profile("module", control_period=1e-3, computation_delay=True)
    other = _composed(paper_a, module)
    assert other.profile == module
    assert not np.array_equal(other.gains(), run.gains())  # its own limits and timing
    with pytest.raises(SampledDesignError, match="control period"):
        _composed(paper_a, get_profile("ideal"))


def _suite(tmp_path, controllers: str):
    text = textwrap.dedent(
        """\
        suite: t
        duration: 1
        assemblies: [paper_a]
        profiles: [ideal, hebi]
        controllers:
        """
    )
    path = tmp_path / "s.yaml"
    path.write_text(text + textwrap.indent(textwrap.dedent(controllers), "  "))
    return path


def test_a_controller_runs_only_under_its_profiles(tmp_path):
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.suite import load_suite

    path = _suite(
        tmp_path,
        """\
        - fuzzy
        - {name: design, controller: fuzzy_sampled, profiles: [heb*]}
        - {name: cont, controller: fuzzy_sampled, params: {profile: hebi}, profiles: [ideal]}
        """,
    )
    cells = prepare_suite(load_suite(path)).cells
    got = sorted((c.profile, c.controller) for c in cells)
    assert got == [("hebi", "design"), ("hebi", "fuzzy"), ("ideal", "cont"), ("ideal", "fuzzy")]
    bad = _suite(tmp_path, "- {name: d, controller: fuzzy_sampled, profiles: [industrial]}\n")
    with pytest.raises(SuiteError, match=r"controllers\[0\].profiles.*runs under no profile"):
        prepare_suite(load_suite(bad))


def test_the_shipped_suite_is_every_assembly_under_three_drives():
    from modarm.benchmark.suite import load_suite

    suite = load_suite(deploy.suite_path())
    names = [p.name for p in suite.profiles]
    assert set(deploy.DRIVES) < set(names) and deploy.IDEAL in names
    drives = {p.name: p for p in suite.profiles}
    for d in deploy.DRIVES:
        over = dict(drives[d].overrides)
        prof = get_profile(drives[d].profile, **over)
        assert prof.control_period == 1e-3 and prof.computation_delay, d
    ctrl = {c.name: c for c in suite.controllers}
    assert set(deploy.COLUMNS) <= set(ctrl)
    for d in deploy.DRIVES:
        assert ctrl[f"design_ideal[{d}]"].profiles == (deploy.IDEAL,)
    assert suite.assemblies[0].text == "*" and suite.assemblies[1].text == "example:*"


def _entry(e, over=0.0, div=None):
    return deploy.Entry("done", e, over, div)


def test_kappa_m_over_the_reference_against_an_independent_computation():
    import pinocchio as pin
    from scipy.linalg import eigh

    from modarm.benchmark.prepare import prepare_suite
    from modarm.sim.experiments import robot_case

    prepared = prepare_suite(deploy.load_deploy_suite(assemblies=("paper_a",)))
    a = prepared.assembly("paper_a")
    got = deploy.suite_couplings(prepared)
    assert set(got) == {"paper_a"}
    kappa, bar = got["paper_a"]
    assert bar == 5.0
    model = a.robot.model
    m = np.array([1 / 30 + 4 * 0.15**2, 0.1233])  # paper_a's own segments (the paper's M)
    ref = robot_case(a.robot, None, 10.0, source="paper_a").reference  # the paper's reference
    want = 0.0
    for t in np.linspace(0.0, 10.0, deploy.COUPLING_SAMPLES):
        mass = pin.crba(model, model.createData(), ref.evaluate(t)[0])
        mass = np.triu(mass) + np.triu(mass, 1).T
        want = max(want, float(eigh(np.diag(m), mass, eigvals_only=True).max()))
    assert kappa == pytest.approx(want, rel=1e-3)  # m to the paper's 4 digits
    assert 4.0 < kappa < bar


def test_a_row_beyond_the_coupling_allowance_is_marked():
    ok = deploy.DeployRow("a", "hebi", {"design": _entry(0.04)}, _entry(0.02), (2.5, 5.0))
    beyond = deploy.DeployRow(
        "b", "hebi", {"design": _entry(None, div=2.2)}, _entry(0.1), (9.94, 5.0)
    )
    assert (ok.beyond_allowance, beyond.beyond_allowance) == (False, True)
    text = deploy.table_markdown([ok, beyond])
    assert "| a | hebi | 2.5 |" in text and "| b | hebi | **9.94** > 5 |" in text
    assert "kappa_m > kappa_bar (the design's assumption does not hold): b" in (
        deploy.bars_summary([ok, beyond])
    )
    assert deploy.DeployRow("c", "hebi", {}, _entry(0.1)).beyond_allowance is None


def test_the_bars_of_a_row():
    def row(design, ideal, ct):
        cells = {"design": design, deploy.CT_MODEL_ERROR: ct}
        return deploy.DeployRow("a", "hebi", cells, ideal)

    good = row(_entry(0.04), _entry(0.02), _entry(0.03))
    assert (good.holds, good.within_ideal, good.meets_bar) == (True, True, True)
    slack = row(_entry(0.07), _entry(0.02), _entry(0.06))  # ct misses 0.05: no bar
    assert (slack.holds, slack.within_ideal, slack.meets_bar) == (True, False, None)
    div = row(_entry(None, div=1.5), _entry(0.02), _entry(0.01))
    assert (div.holds, div.within_ideal, div.meets_bar) == (False, False, False)
    lost = row(deploy.MISSING, deploy.MISSING, deploy.MISSING)
    assert (lost.holds, lost.within_ideal, lost.meets_bar) == (None, None, None)
    text = deploy.table_markdown([good, div])
    assert "diverged 1.5 s" in text and "**no**" in text
    assert "never diverges: 1 of 2 (not: a/hebi)" in deploy.bars_summary([good, div])


# --- the guarantees with per-joint constants ----------------------------------------------


def test_per_joint_constants_reduce_to_the_papers():
    from modarm.control import DecentralizedController
    from modarm.hinf.constants import law_constants
    from modarm.sampled.controller import SampledFuzzyController

    case = paper_case("paper_a")
    paper = law_constants(DecentralizedController(case.reference))
    off = law_constants(
        SampledFuzzyController(case.reference, case.robot.plant, "hebi", elements="none")
    )
    for name in ("p", "q", "rho", "eta_f", "eta_g", "eta_p"):
        assert np.array_equal(getattr(paper, name), getattr(off, name)), name
    assert paper.slices == off.slices and paper.uniform_rho == 0.05
    design = SampledFuzzyController(case.reference, case.robot.plant, "hebi")
    c = law_constants(design)
    for i, j in enumerate(design.design.joints):
        assert c.rho[i] == j.rho and c.eta_f[i] == 5.0 * j.eta_scale_f
        assert c.eta_p[i] == 100.0 * j.eta_scale
        np.testing.assert_array_equal(c.p[i], design.joint_params(i).p)


def test_window_terms_with_per_joint_levels_equal_the_scalar_form():
    from modarm.hinf.inequality import window_terms

    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 101)
    eqe, w2 = rng.uniform(0, 1, t.size), rng.uniform(0, 2, t.size)
    res = (rng.uniform(size=t.size) > 0.5).astype(float)
    t_z = t[::10]
    v = {"e": rng.uniform(size=t_z.size), "theta_f": rng.uniform(size=t_z.size)}
    rho = 0.07
    a = window_terms(t, eqe, w2, res, t_z, v, rho, 0.2)
    b = window_terms(t, eqe, w2, res, t_z, v, rho, 0.2, rho**2 * w2)
    assert a.int_rho2_w2 is None and b.int_rho2_w2 is not None
    np.testing.assert_allclose(b.rho2_int_w2, a.rho2_int_w2, rtol=1e-14)
    np.testing.assert_allclose(b.min_margin, a.min_margin, rtol=1e-12, atol=1e-15)
    assert (a.holds, a.inside_residual_set) == (b.holds, b.inside_residual_set)


def test_the_guarantee_row_splits_the_change_of_v_into_its_parts():
    """2 dV of each part of eq. (31) on the window sums to 2V(T) - 2V(t0), and the row
    shows the four parts, the margin RHS - LHS and its smallest value."""
    from modarm.hinf.inequality import V_PARTS, window_terms
    from modarm.sampled.guarantees import GuaranteeRow, guarantee_markdown, two_dv_parts

    rng = np.random.default_rng(5)
    t = np.linspace(0.0, 1.0, 101)
    eqe, w2 = rng.uniform(0, 1, t.size), rng.uniform(0, 2, t.size)
    res = (rng.uniform(size=t.size) > 0.5).astype(float)
    t_z = t[::10]
    v = {k: rng.uniform(size=t_z.size) for k in V_PARTS}
    w = window_terms(t, eqe, w2, res, t_z, v, 0.07, 0.2)
    parts = two_dv_parts(w)
    assert len(parts) == 4
    np.testing.assert_allclose(sum(parts), w.two_v_end - w.two_v_t0, rtol=1e-12, atol=1e-15)
    for k, d in zip(V_PARTS, parts, strict=True):
        j0 = int(np.argmin(np.abs(t_z - w.t0)))
        assert d == pytest.approx(2.0 * (v[k][-1] - v[k][j0]), rel=1e-12, abs=1e-15)
    row = guarantee_markdown([GuaranteeRow("a", "hebi", "design", None, w, (0.07, 0.07))])
    cells = row.splitlines()[-1].split(" | ")
    assert cells[6] == ", ".join(f"{d:.3g}" for d in parts)
    assert cells[9] == f"{w.margin:.3g} ({w.min_margin:.3g})"


def test_the_guarantee_cells_are_each_drives_fuzzy_laws_and_the_continuous_design():
    """Per drive: the paper's parameters, the design, and the design for that drive run in
    continuous time (its ``design_ideal[DRIVE]`` cell under ``ideal``), in that order."""
    from modarm.benchmark.prepare import prepare_suite
    from modarm.sampled.guarantees import CONTINUOUS, CONTROLLERS, guarantee_cells

    prepared = prepare_suite(deploy.load_deploy_suite(assemblies=("paper_a", "arm4")))
    picked = guarantee_cells(prepared, deploy.DRIVES)
    names = (*CONTROLLERS, CONTINUOUS)
    want = [(a, d, c) for a in ("paper_a", "arm4") for d in deploy.DRIVES for c in names]
    assert [(cell.assembly, d, c) for cell, d, c in picked] == want
    for cell, d, c in picked:
        if c == CONTINUOUS:
            assert (cell.profile, cell.controller) == (deploy.IDEAL, f"design_ideal[{d}]")
        else:
            assert (cell.profile, cell.controller) == (d, c)
    assert guarantee_cells(prepared, ("hebi",))[2][0].controller == "design_ideal[hebi]"
