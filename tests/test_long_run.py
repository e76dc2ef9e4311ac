"""The long-run claim: with the named robust modification the paper's controller stays on
its trajectory for 600 s on all six shipped assemblies (last 10 s: max |e| <= 5.3 mrad).

Slow (minutes per assembly on the compiled loop): run with ``python -m pytest -m slow
tests/test_long_run.py``.
The paper's laws as written leave the trajectory between 89 s and 188 s on the same
assemblies (bench/drift.py); this guards the modification, not the paper.
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.control import ControllerParams, RobustModification
from modarm.sim import DEFAULT_STEP, Backend, SimulationConfig
from modarm.sim.experiments import (
    ControllerChoice,
    ControllerKind,
    default_case,
    paper_case,
    run_case,
)
from modarm.util.paths import ASSEMBLIES_DIR

SIX = ("paper_a", "paper_b", "arm3_spatial", "arm4", "arm6_anthropomorphic", "arm7_redundant")
DURATION = 600.0  # [s]
LAST = 10.0  # [s] window at the end
BOUND = 5.3e-3  # [rad]


@pytest.mark.slow
@pytest.mark.parametrize("name", SIX)
def test_robust_controller_stays_on_its_trajectory_for_600_s(name):
    case = (
        paper_case(name)
        if name.startswith("paper_")
        else default_case(load_robot(ASSEMBLIES_DIR / f"{name}.yaml"))
    )
    cfg = SimulationConfig(
        duration=DURATION,
        step=DEFAULT_STEP,
        backend=Backend.FAST,
        record_every=200,
        state_record_every=200_000,
        progress=False,
    )
    params = ControllerParams(robust=RobustModification.recommended())
    res, err = run_case(case, ControllerChoice(ControllerKind.FUZZY), cfg, params)
    assert err is None, f"{name}: {err}"
    assert res.t[-1] == pytest.approx(DURATION)
    last = res.t >= DURATION - LAST - 1e-9
    worst = float(np.abs(res.e[last]).max())
    print(f"{name}: max |e| over the last {LAST:g} s = {worst * 1e3:.3f} mrad")
    assert worst <= BOUND, f"{name}: {worst * 1e3:.3f} mrad > {BOUND * 1e3} mrad"
