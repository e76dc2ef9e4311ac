"""``fuzzy_sampled`` in closed loop on real drives (slow: one driver compile, 10 s runs).

* Plain and compiled paths agree to 1e-9 (the same kernel, run by the Python reference
  backend and by the compiled driver) under the ``hebi`` profile, where the boundary layer,
  the floor and the drive's delay, quantisation and lag all act.
* The bars of issue 23, on the assemblies where the robustness study saw the paper's law
  fail under ``hebi`` (paper_a, paper_b, arm4) and on the HEBI kit, with the cells of the
  shipped deployment suite (benchmarks/deploy-v1.yaml: T_s = 1 ms with the one-period
  delay, 10 s, errors after 5 s): the paper's law fails on the three (diverges, or max |e|
  after settling above the robustness study's FAIL_ERROR = 0.1 rad: its finding,
  re-measured here so the test can fail if the premise changes); the design never
  diverges; and its max |e| after settling stays within 3x its own continuous-time ideal
  run (``design_ideal[hebi]``: the same numbers, profile ``ideal``), the issue's stated bar.
* example:so101 under ``hebi``: the design within 3x its continuous-time run and never beyond
  its torque limit; without ``ADAPTATION_CAP`` (the theta_f law's integral beyond the joint's
  K_max on the gripper) it is not (docs/sampled_design.md, sections 4 and 8).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modarm.actuation.profile import get_profile
from modarm.sampled import deploy
from modarm.sampled.controller import SampledFuzzyController
from modarm.sim import Backend, SimulationConfig, simulate
from modarm.sim.experiments import paper_case
from modarm.studies.robustness import FAIL_ERROR

pytestmark = pytest.mark.slow


def test_plain_and_compiled_paths_agree_under_the_hebi_profile():
    case = paper_case("paper_a")
    prof = get_profile("hebi")
    ctrl = SampledFuzzyController(case.reference, case.robot.plant, prof)
    cfg = SimulationConfig(duration=0.06, step=5e-5, progress=False, backend=Backend.FAST)
    fast = simulate(case.robot.plant, ctrl, case.q0, config=cfg, actuation=prof)
    plain = simulate(
        case.robot.plant,
        ctrl,
        case.q0,
        config=dataclasses.replace(cfg, backend=Backend.REFERENCE),
        actuation=prof,
    )
    assert fast.q.shape == plain.q.shape and fast.q.shape[0] > 50
    assert np.abs(fast.q - plain.q).max() <= 1e-9
    assert np.abs(fast.tau - plain.tau).max() <= 1e-9 * max(1.0, np.abs(fast.tau).max())
    assert fast.record["controller"]["name"] == "fuzzy_sampled"
    assert len(fast.record["controller"]["design"]["joints"]) == 2


@pytest.mark.parametrize(
    "name, paper_fails",
    [("paper_a", True), ("paper_b", True), ("arm4", True), ("hebi_A-2085-06", False)],
)
def test_design_holds_at_1khz_with_delay_where_the_paper_law_diverges(name, paper_fails):
    from modarm.benchmark.prepare import prepare_suite

    prepared = prepare_suite(deploy.load_deploy_suite(assemblies=(name,)))
    robot = prepared.assembly(name)
    cells = {(c.profile, c.controller): c for c in prepared.cells}

    def run(profile, controller):
        cell = cells[(profile, controller)]
        return deploy.run_options(robot.robot, cell.options, robot.source.stem)

    paper = run("hebi", "fuzzy")
    design = run("hebi", "design")
    ideal = run(deploy.IDEAL, "design_ideal[hebi]")
    if paper_fails:  # the study's failure: diverged, or max |e| after settling > FAIL_ERROR
        assert paper.diverged or paper.max_e > FAIL_ERROR
    row = deploy.DeployRow(name, "hebi", {"design": design}, ideal)
    assert row.holds and ideal.tracked
    assert row.within_ideal
    assert cells[("hebi", "design")].options.profile.control_period == 1e-3


def test_guarantees_on_a_sampled_run_term_by_term():
    """Eq. (44) on [0.5, 1] s of the design's run on paper_a under ``hebi`` (the suite's cell,
    1 s), every term recomputed here: int e^T Q e (scipy's trapezoid), the e-part of V with
    each joint's P_i, the margin from the terms; eq. (43)'s fraction in [0, 1]."""
    from scipy.integrate import trapezoid

    from modarm.benchmark.prepare import prepare_suite
    from modarm.decomposition import LocalSplit
    from modarm.sampled.guarantees import check_options

    suite = dataclasses.replace(
        deploy.load_deploy_suite(assemblies=("paper_a",)), duration=1.0, settle=0.5
    )
    prepared = prepare_suite(suite)
    cell = next(c for c in prepared.cells if (c.profile, c.controller) == ("hebi", "design"))
    robot = prepared.assembly("paper_a")
    res, ctrl, rep, err = check_options(
        robot.robot, cell.options, source="paper_a", window_start=0.5
    )
    assert err is None and rep is not None
    w = rep.split(LocalSplit.AVERAGE).window(0.5)
    k = res.t >= 0.5 - 1e-12
    q = np.asarray(ctrl.params.q)
    eqe = q[0, 0] * res.e**2 + 2 * q[0, 1] * res.e * res.ed + q[1, 1] * res.ed**2
    np.testing.assert_allclose(w.int_eqe, trapezoid(eqe[k].sum(axis=1), res.t[k]), rtol=1e-9)
    kz = int(np.argmin(np.abs(res.t_z - 0.5)))
    iz = int(np.argmin(np.abs(res.t - res.t_z[kz])))
    v_e = 0.0
    for i in range(ctrl.n):
        p = np.asarray(ctrl.joint_params(i).p)
        x = np.array([res.e[iz, i], res.ed[iz, i]])
        v_e += 0.5 * x @ p @ x
    np.testing.assert_allclose(w.v_t0["e"], v_e, rtol=1e-9)
    assert w.lhs == pytest.approx(w.two_v_end + w.int_eqe, rel=1e-12)
    assert w.margin == pytest.approx(w.two_v_t0 + w.rho2_int_w2 - w.lhs, rel=1e-12, abs=1e-12)
    assert 0.0 <= w.inside_residual_set <= 1.0
    assert rep.rho == max(j.rho for j in ctrl.design.joints) > ctrl.params.rho  # raised r_i


def test_the_adaptation_cap_keeps_so101_within_its_continuous_time_error_under_hebi():
    from modarm.benchmark.prepare import prepare_suite
    from modarm.sampled.design import DEFAULT_ELEMENTS, Element

    name = "example:so101"
    prepared = prepare_suite(deploy.load_deploy_suite(assemblies=(name,)))
    robot = prepared.assembly(name)
    cells = {(c.profile, c.controller): c for c in prepared.cells}

    def run(profile, controller, **params):
        opts = cells[(profile, controller)].options
        if params:
            extra = tuple(params.items())
            opts = dataclasses.replace(opts, controller_params=opts.controller_params + extra)
        return deploy.run_options(robot.robot, opts, robot.source.stem)

    ideal = run(deploy.IDEAL, "design_ideal[hebi]")
    design = run("hebi", "design")
    row = deploy.DeployRow(name, "hebi", {"design": design}, ideal)
    assert row.holds and row.within_ideal and design.over_limit == 0.0, (design, ideal)
    uncapped = "+".join(sorted(e.value for e in DEFAULT_ELEMENTS - {Element.ADAPTATION_CAP}))
    before = run("hebi", "design", elements=uncapped)
    assert before.tracked and before.max_e > deploy.IDEAL_FACTOR * ideal.max_e, before
    assert before.over_limit > 0.0
