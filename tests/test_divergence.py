"""A diverging run on the plain-Python path: SimulationDivergedError before any overflow.

The fuzzy loop on paper_a at h = 1e-3 s (far outside RK4's stability region for
the stiff loop, see modarm.sim.config.DEFAULT_STEP) blows up within a few steps,
between two bound checks; an initial state of 1e300 rad is out of bounds before
the first step. Both must be reported with joint, time and quantity and keep the
partial result, never as OverflowError (or any other raw numerical error).
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.cli import main
from modarm.control import DecentralizedController
from modarm.control.trajectories import paper_reference_a
from modarm.errors import SimulationDivergedError
from modarm.results.result import SimulationResult
from modarm.sim import Backend, SimulationConfig, simulate
from modarm.util.paths import ASSEMBLIES_DIR

QUANTITIES = {"q", "qd", "tau", "q/qd", "z", "e", "ed", "s"}


@pytest.fixture(scope="module")
def paper_a():
    from conftest import shipped_robot

    return shipped_robot("paper_a")


@pytest.mark.parametrize(
    ("q0", "step"),
    [([2.0, 2.0], 1e-3), ([2.0, 2.0], 1e-2), ([1e300, 0.0], 1e-4)],
    ids=["h=1e-3", "h=1e-2", "q0=1e300"],
)
def test_plain_path_divergence_is_named_with_a_partial_result(paper_a, q0, step):
    ctrl = DecentralizedController(paper_reference_a())
    cfg = SimulationConfig(duration=2.0, step=step, backend=Backend.REFERENCE, progress=False)
    with np.errstate(all="ignore"), pytest.raises(SimulationDivergedError) as info:
        simulate(paper_a.plant, ctrl, q0, None, cfg)
    err = info.value
    assert err.joint in paper_a.plant.joint_names
    assert 0.0 <= err.time <= 2.0
    assert err.quantity in QUANTITIES
    assert err.joint in str(err) and f"t = {err.time:.4f} s" in str(err)
    part = err.partial
    assert isinstance(part, SimulationResult) and len(part.t) >= 1
    assert part.t[-1] <= err.time + 1e-12


def test_cli_keeps_the_partial_result_of_a_diverged_run(tmp_path, capsys):
    stem = tmp_path / "run_h1e-3"
    argv = ["simulate", str(ASSEMBLIES_DIR / "paper_a.yaml"), "--step", "1e-3", "--integrator"]
    argv += ["rk4", "--backend", "reference"]  # RK4 as asked (AUTO would go stiff), plain path
    rc = main([*argv, "--duration", "2", "-o", str(stem)])
    cap = capsys.readouterr()
    assert rc == 1, cap.err
    assert "DIVERGED" in cap.out and "joint '" in cap.out
    assert "internal error" not in cap.err and "Traceback (most recent" not in cap.err
    back = SimulationResult.load(stem)
    assert back.t[-1] < 2.0 and back.record["assembly"]["name"] == "paper_a"
