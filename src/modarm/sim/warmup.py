"""``python -m modarm.sim.warmup``: compile the simulation core once (numba, cached on disk).

``scripts/install.sh`` runs it, so that a first ``modarm simulate`` does not sit silent
for the half minute of numba compilation. The driver is compiled per controller kernel
set (:mod:`modarm.sim.compiled`): this compiles it for the built-in controllers (the
fuzzy law, PD, PID and computed torque); others (a user's kernels, installed plugins)
compile on first use. It also compiles the batch fuzzy basis (:mod:`modarm.fuzzy.batch`).
"""

from __future__ import annotations

import time

import numpy as np

from modarm.control.kind import ControllerKind

WARM_KINDS = (ControllerKind.FUZZY, ControllerKind.PD, ControllerKind.PID, ControllerKind.CT)
"""The controllers compiled ahead: the built-ins (``modarm reproduce`` runs FUZZY, PD, CT)."""


def warm_up(kinds: tuple[ControllerKind, ...] = WARM_KINDS) -> float:
    """Run 10 compiled steps of paper_a per controller kind (compiling or loading the
    cache); returns the wall time [s]."""
    from modarm.control import GainSet
    from modarm.sim.config import SimulationConfig
    from modarm.sim.experiments import ControllerChoice, build_controller, paper_case
    from modarm.sim.loop import run_loop

    t0 = time.perf_counter()
    case = paper_case("paper_a")
    for kind in kinds:
        gains = None if kind is ControllerKind.FUZZY else GainSet.PAPER
        ctrl = build_controller(ControllerChoice(kind, gains), case)
        x0 = np.concatenate((case.q0, case.qd0, ctrl.initial_state()))
        run_loop(case.robot.plant, ctrl, x0, SimulationConfig(duration=5e-4, progress=False))
    _warm_spline_reference(case)
    _warm_fuzzy_batch()
    return time.perf_counter() - t0


def _warm_fuzzy_batch() -> None:
    """The compiled batch basis (:mod:`modarm.fuzzy.batch`, one- and two-input), which the
    H-infinity check of ``modarm reproduce`` evaluates at every record sample."""
    from modarm.fuzzy import FuzzyBasis, default_q_sets, default_qd_sets

    FuzzyBasis((default_q_sets(),)).xi_batch(np.zeros((1, 1)))
    FuzzyBasis((default_q_sets(), default_qd_sets())).xi_batch(np.zeros((1, 2)))


def _warm_spline_reference(case) -> None:
    """The fuzzy law on a spline reference (what ``--trajectory FILE`` and ``--task`` give):
    its reference table has other types than the closed forms', so the driver is compiled
    for it too. The spline is made from a small CSV of paper_a's own reference."""
    import tempfile
    from pathlib import Path

    from modarm.control import DecentralizedController
    from modarm.sim.config import SimulationConfig
    from modarm.sim.loop import run_loop
    from modarm.tasks.joint_file import load_joint_reference

    t = np.linspace(0.0, 0.1, 11)
    q = case.reference.sample(t)[0]
    names = case.robot.plant.joint_names
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "warmup.csv"
        lines = ["time," + ",".join(names)]
        lines += [",".join(repr(float(v)) for v in (ti, *qi)) for ti, qi in zip(t, q, strict=True)]
        path.write_text("\n".join(lines) + "\n")
        ref = load_joint_reference(path, case.robot.plant, duration=0.05)
    ctrl = DecentralizedController(ref)
    x0 = np.concatenate((ref.evaluate(0.0)[0], case.qd0, ctrl.initial_state()))
    run_loop(case.robot.plant, ctrl, x0, SimulationConfig(duration=5e-4, progress=False))


if __name__ == "__main__":
    print(f"modarm: simulation core ready ({warm_up():.1f} s)")
