"""The robustness study as suites of the benchmark engine, on a tiny size.

Its rules (one cell per controller and profile, sweeps stop at the first failure), its
files, its store (run again: nothing runs, the same numbers), and an independent oracle:
every cell equals the run the study made before it was a suite, written out here (the
paper case, the study's controller options, every step recorded) and measured with numpy
on that record: max |e| after settling and the peak command equal as floats, the RMS
error to 1e-12 (the engine pools per joint, numpy over every sample), the step and the
integrator equal.
"""

from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest

from modarm.actuation.errors import ActuationConfigError
from modarm.actuation.profile import ProfileName, VelocityEstimate, get_profile
from modarm.benchmark.prepare import prepare_suite
from modarm.control import ControllerKind, GainSet
from modarm.sim.composition import RunOptions, compose_run
from modarm.sim.experiments import paper_case
from modarm.studies.robustness import (
    CONTROLLERS,
    FAIL_ERROR,
    NOISE_PERIOD,
    StudyController,
    StudySize,
    UserController,
    controller_entry,
    profiles_suite,
    run_study,
)
from modarm.studies.robustness_report import write_study


def _user_pid() -> UserController:
    """The shipped example PID from its file, with its gains (``--controller FILE.py:Class
    --param ...``); its driver is the one tests/test_example_controllers.py compiles."""
    spec = Path(__file__).resolve().parents[1] / "examples/controllers/decentralized_pid.py"
    return UserController(f"{spec}:DecentralizedPID", (("kp", 300.0), ("ki", 900.0), ("kd", 40.0)))


TINY = StudySize(
    duration=0.1,
    settle=0.05,
    assemblies=("paper_a",),
    profiles=(ProfileName.IDEAL, ProfileName.HEBI),
    periods=(1e-4, 4e-3),
    noises=(1e-5, 1.0),
    controllers=(_user_pid(),),
)


def _oracle_options(label: str, user: UserController) -> dict:
    """The study's controllers as RunOptions fields, written independently of the suite."""
    return {
        "fuzzy": {},
        "fuzzy_robust": {"robust": True},
        "pd_fair": {"controller": ControllerKind.PD, "gains": GainSet.FAIR},
        "ct_fair_mass+20%": {
            "controller": ControllerKind.CT,
            "gains": GainSet.FAIR,
            "controller_params": (("mass_scale", 1.2),),
        },
        user.value: {"controller": user.spec, "controller_params": user.params},
    }[label]


def _oracle_profile(cell):
    if cell.part == "profiles":
        return get_profile(cell.profile)
    if cell.part == "noise":
        return get_profile(
            "ideal",
            control_period=NOISE_PERIOD,
            q_noise=cell.q_noise,
            velocity=VelocityEstimate.DIFFERENCE,
            velocity_filter=5e-4,
        )
    delay = {"computation_delay": True} if cell.part == "period_delay" else {}
    return get_profile("ideal", control_period=cell.control_period, **delay)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    db = tmp_path_factory.mktemp("rob") / "robustness.sqlite"
    return run_study(TINY, db, workers=2)


def test_tiny_study_rules_and_files(study, tmp_path):
    """A user controller beside the built-in ones gets the same cells in every part,
    labelled with its name and parameters; sweeps stop at the first failure."""
    user = TINY.controllers[0]
    res = study
    labels = [k.value for k in CONTROLLERS] + [user.value]
    assert user.value.endswith("decentralized_pid.py:DecentralizedPID[kp=300 ki=900 kd=40]")
    prof = [c for c in res.cells if c.part == "profiles"]
    assert len(prof) == len(labels) * 2
    assert [c.controller for c in prof[::2]] == labels  # built-ins first, then the user's
    assert all(c.status == "done" for c in res.cells)
    for part in ("period", "period_delay", "noise"):
        for label in labels:
            cells = [c for c in res.cells if c.part == part and c.controller == label]
            assert cells
            assert all(not c.failed for c in cells[:-1])  # stops at the first failure
            for c in cells:
                e = c.metrics.get("max_abs_e")
                assert c.failed == (c.diverged or e is None or e > FAIL_ERROR)
    paths = write_study(res, tmp_path, torque=False)
    names = {p.name for p in paths}
    assert {"robustness.md", "robustness.json", "robustness_period.png"} <= names
    assert {"robustness-profiles.md", "robustness-profiles_heatmap.png"} <= names
    bench = (tmp_path / "robustness-profiles.md").read_text()
    assert all(label in bench for label in labels)  # the engine's report of part 1
    data = json.loads((tmp_path / "robustness.json").read_text())
    assert len(data["cells"]) == len(res.cells)
    text = (tmp_path / "robustness.md").read_text()
    assert "| paper_a | fuzzy | hebi |" in text and "hold and one-period computation delay" in text
    assert f"| paper_a | {user.value} | ideal |" in text
    assert data["size"]["controllers"][0]["spec"] == user.spec


def test_cells_equal_the_study_runs_before_it_was_a_suite(study):
    """Oracle: each cell run as the study ran it (paper case, every step recorded) and
    measured on the record with numpy."""
    case = paper_case("paper_a")
    user = TINY.controllers[0]
    for c in study.cells:
        opts = RunOptions(
            **_oracle_options(c.controller, user),
            duration=TINY.duration,
            record_rate=None,
            seed=TINY.seed,
            profile=_oracle_profile(c),
            progress=False,
        )
        composed = compose_run(case.robot, opts, case=case)
        res, err = composed.run()
        m = c.metrics
        assert (m["step"], m["integrator"]) == (composed.plan.step, composed.plan.integrator.value)
        assert m["diverged"] == (err is not None)
        sel = res.t >= TINY.settle - 1e-12
        e = (res.q - res.y)[sel]
        assert m["max_abs_e"] == float(np.max(np.abs(e))), c.cell.label
        assert m["peak_tau_cmd"] == float(np.max(np.abs(res.tau_cmd))), c.cell.label
        rms = math.sqrt(float(np.mean(e**2)))
        assert abs(m["rms_e"] - rms) <= 1e-12 * rms, c.cell.label


def test_run_again_reads_the_store(study):
    """The same study on the same store runs nothing and gives the same numbers."""
    with sqlite3.connect(study.db) as con:
        before = con.execute("SELECT key, recorded_at FROM runs ORDER BY key").fetchall()
    again = run_study(TINY, study.db, workers=1)
    with sqlite3.connect(study.db) as con:
        after = con.execute("SELECT key, recorded_at FROM runs ORDER BY key").fetchall()
    assert after == before and len(before) == len({c.cell.key for c in study.cells})
    assert [c.to_dict() for c in again.cells] == [c.to_dict() for c in study.cells]


def _cell(prepared, controller: str, profile: str = "ideal"):
    return next(c for c in prepared.cells if (c.controller, c.profile) == (controller, profile))


def test_computed_torque_believes_every_link_mass_20_percent_too_large():
    prepared = prepare_suite(profiles_suite(TINY))
    a = prepared.assembly("paper_a")
    cell = _cell(prepared, StudyController.CT_MASS_ERROR.value)
    ctrl = compose_run(a.robot, cell.options, source=a.source.stem).controller
    plant = a.robot.plant
    assert ctrl.model is not plant
    for x, y in zip(plant.model.inertias[1:], ctrl.model.model.inertias[1:], strict=True):
        assert abs(y.mass - 1.2 * x.mass) <= 1e-12 * x.mass
    assert abs(ctrl.model.total_mass - 1.2 * plant.total_mass) < 1e-9


def test_the_study_builds_only_what_it_was_asked_for():
    """A kind that is neither a StudyController nor a UserController is refused by name
    (nothing falls back to another law); a UserController builds its own class."""
    with pytest.raises(ActuationConfigError, match="controller"):
        controller_entry("ct", "controllers[0]")
    prepared = prepare_suite(profiles_suite(TINY))
    a = prepared.assembly("paper_a")
    cell = _cell(prepared, TINY.controllers[0].value)
    ctrl = compose_run(a.robot, cell.options, source=a.source.stem).controller
    assert type(ctrl).__name__ == "DecentralizedPID"
    assert list(ctrl.to_dict()["kp"]) == [300.0] * a.robot.plant.n


def test_steps_are_planned_per_assembly_and_divide_the_control_period():
    """The study's steps come from the stability estimate: on the HEBI kit the continuous
    fuzzy runs take the stiff integrator (RK4's bound is far below 5e-5 s there), and a
    sampled run's step divides its control period and keeps the plant accurate,
    |lambda_plant| h <= PLANT_ACCURACY = 1 (lambda_plant = 2.785 / h_max)."""
    from modarm.sim.config import Integrator
    from modarm.sim.stability import RK4_REAL_LIMIT
    from modarm.sim.step_plan import PLANT_ACCURACY

    size = StudySize(duration=1.0, assemblies=("hebi_A-2084-01", "paper_a"), settle=0.5)
    prepared = prepare_suite(profiles_suite(size))

    def plan(assembly, profile):
        a = prepared.assembly(assembly)
        cell = next(
            c
            for c in prepared.cells
            if (c.assembly, c.controller, c.profile) == (assembly, "fuzzy", profile)
        )
        return compose_run(a.robot, cell.options, source=a.source.stem).plan

    cont = plan("hebi_A-2084-01", "ideal")
    assert cont.integrator is Integrator.STIFF and cont.rk4_step_max < 1e-6
    for name in ("hebi", "industrial"):
        prof = get_profile(name)
        p = plan("hebi_A-2084-01", name)
        ratio = prof.control_period / p.step
        assert abs(ratio - round(ratio)) < 1e-9 and p.integrator is Integrator.RK4
        lam = RK4_REAL_LIMIT / p.estimate.plant_rk4_step
        assert lam * p.step <= PLANT_ACCURACY
        assert lam * prof.control_period / (round(ratio) - 1) > PLANT_ACCURACY  # the largest
    p = plan("paper_a", "ideal")
    assert (p.step, p.integrator) == (5e-5, Integrator.RK4)  # the paper's step


def test_the_command_line_names_a_bad_controller_before_anything_runs():
    """``modarm study robustness --controller NAME``: an unknown name is refused at parse
    time with the registry's named error; known ones become UserControllers with --param."""
    import argparse

    from modarm.commands._studies import robustness as cmd
    from modarm.control.registry import UnknownControllerError

    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    args = parser.parse_args(["--out", "x", "--controller", "pid", "--param", "kp=300,200"])
    size = cmd.size_from_args(args)
    assert size.controllers == (UserController("pid", (("kp", (300.0, 200.0)),)),)
    bad = parser.parse_args(["--out", "x", "--controller", "no_such_law"])
    with pytest.raises(UnknownControllerError, match="no_such_law"):
        cmd.size_from_args(bad)
