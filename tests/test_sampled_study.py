"""``fuzzy_sampled`` in closed loop on real drives (slow: one driver compile, 10 s runs).

* Plain and compiled paths agree to 1e-9 (the same kernel, run by the Python reference
  backend and by the compiled driver) under the ``hebi`` profile, where the boundary layer,
  the floor and the drive's delay, quantisation and lag all act.
* The bars of issue 23, on the assemblies where the robustness study saw the paper's law
  fail under ``hebi`` (paper_a, paper_b, arm4) and on the HEBI kit, at T_s = 1 ms with the
  one-period delay: the paper's law fails on the three (diverges, or max |e| after settling
  above the study's FAIL_ERROR = 0.1 rad: the study's finding, re-measured
  here so the test can fail if the premise changes); the design never diverges; and its
  max |e| after settling stays within 3x its own continuous-time ideal run (same numbers,
  profile ``ideal``), the issue's stated bar.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from modarm.actuation.profile import get_profile
from modarm.sampled.controller import SampledFuzzyController
from modarm.sampled.deploy import drive_profile, run_row
from modarm.sim import Backend, SimulationConfig, simulate
from modarm.sim.experiments import paper_case
from modarm.studies.robustness import FAIL_ERROR

pytestmark = pytest.mark.slow

DURATION, SETTLE = 10.0, 5.0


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
    from modarm.studies.robustness import _case

    case = _case(name)
    paper = run_row(name, case, "hebi", "fuzzy", DURATION, SETTLE)
    design = run_row(name, case, "hebi", "fuzzy_sampled", DURATION, SETTLE)
    ideal = run_row(name, case, "hebi", "fuzzy_sampled@ideal", DURATION, SETTLE)
    if paper_fails:  # the study's failure: diverged, or max |e| after settling > FAIL_ERROR
        assert paper.diverged_at is not None or paper.max_e > FAIL_ERROR
    assert design.diverged_at is None and ideal.diverged_at is None
    assert design.max_e is not None and ideal.max_e is not None
    assert design.max_e <= 3.0 * ideal.max_e
    assert drive_profile("hebi").control_period == 1e-3
