"""The robustness study on a tiny size: its rules (one cell per controller and profile,
sweeps stop at the first failure) and its files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from modarm.actuation.errors import ActuationConfigError
from modarm.actuation.profile import ProfileName
from modarm.sim.experiments import paper_case
from modarm.studies.robustness import (
    CONTROLLERS,
    FAIL_ERROR,
    StudyController,
    StudySize,
    UserController,
    build,
    run_study,
    write_study,
)


def test_computed_torque_believes_every_link_mass_20_percent_too_large():
    case = paper_case("paper_a")
    plant = case.robot.plant
    ctrl = build(StudyController.CT_MASS_ERROR, case)
    assert ctrl.label == "ct_fair_mass+20%" and ctrl.model is not plant
    wrong = ctrl.model
    for a, b in zip(plant.model.inertias[1:], wrong.model.inertias[1:], strict=True):
        assert abs(b.mass - 1.2 * a.mass) <= 1e-12 * a.mass
    assert abs(wrong.total_mass - 1.2 * plant.total_mass) < 1e-9


def _user_pid() -> UserController:
    """The shipped example PID from its file, with its gains (``--controller FILE.py:Class
    --param ...``); its driver is the one tests/test_example_controllers.py compiles."""
    spec = Path(__file__).resolve().parents[1] / "examples/controllers/decentralized_pid.py"
    return UserController(f"{spec}:DecentralizedPID", (("kp", 300.0), ("ki", 900.0), ("kd", 40.0)))


def test_tiny_study_rules_and_files(tmp_path):
    """One study run, with a user controller beside the built-in ones (issue 20): it gets
    the same cells in every part, labelled with its name and parameters."""
    user = _user_pid()
    size = StudySize(
        duration=0.1,
        settle=0.05,
        assemblies=("paper_a",),
        profiles=(ProfileName.IDEAL, ProfileName.HEBI),
        periods=(1e-4, 4e-3),
        noises=(1e-5, 1.0),
        controllers=(user,),
    )
    res = run_study(size)
    labels = [k.value for k in CONTROLLERS] + [user.value]
    assert user.value.endswith("decentralized_pid.py:DecentralizedPID[kp=300 ki=900 kd=40]")
    prof = [c for c in res.cells if c.part == "profiles"]
    assert len(prof) == len(labels) * 2
    assert [c.controller for c in prof[::2]] == labels  # built-ins first, then the user's
    for part in ("period", "period_delay", "noise"):
        for label in labels:
            cells = [c for c in res.cells if c.part == part and c.controller == label]
            assert cells
            assert all(not c.failed for c in cells[:-1])  # stops at the first failure
            for c in cells:
                e = c.metrics.get("max_abs_e")
                assert c.failed == (c.diverged or e is None or e > FAIL_ERROR)
    # 1 rad of noise on q: every controller fails
    assert all(c.failed for c in res.cells if c.part == "noise" and c.q_noise == 1.0)
    paths = write_study(res, tmp_path)
    names = {p.name for p in paths}
    assert {"robustness.md", "robustness.json", "robustness_period.png"} <= names
    data = json.loads((tmp_path / "robustness.json").read_text())
    assert len(data["cells"]) == len(res.cells)
    text = (tmp_path / "robustness.md").read_text()
    assert "| paper_a | fuzzy | hebi |" in text and "hold and one-period computation delay" in text
    assert f"| paper_a | {user.value} | ideal |" in text
    assert data["size"]["controllers"][0]["spec"] == user.spec


def test_steps_are_planned_per_assembly_and_divide_the_control_period():
    """The study's steps come from the stability estimate: on the HEBI kit the continuous
    fuzzy runs take the stiff integrator (RK4's bound is far below 5e-5 s there), and a
    sampled run's step divides its control period and keeps the plant accurate,
    |lambda_plant| h <= PLANT_ACCURACY = 1 (lambda_plant = 2.785 / h_max)."""
    from modarm.actuation.profile import get_profile
    from modarm.sim.config import Integrator
    from modarm.sim.stability import RK4_REAL_LIMIT
    from modarm.sim.step_plan import PLANT_ACCURACY, plan_actuated
    from modarm.studies.robustness import StudyController, _case, build

    case = _case("hebi_A-2084-01")
    fuzzy = build(StudyController.FUZZY, case)
    cont = plan_actuated(case.robot.plant, fuzzy, get_profile("ideal"), 1.0)
    assert cont.integrator is Integrator.STIFF and cont.rk4_step_max < 1e-6
    for name in ("hebi", "industrial"):
        prof = get_profile(name)
        plan = plan_actuated(case.robot.plant, fuzzy, prof, 1.0)
        ratio = prof.control_period / plan.step
        assert abs(ratio - round(ratio)) < 1e-9 and plan.integrator is Integrator.RK4
        lam = RK4_REAL_LIMIT / plan.estimate.plant_rk4_step
        assert lam * plan.step <= PLANT_ACCURACY
        assert lam * prof.control_period / (round(ratio) - 1) > PLANT_ACCURACY  # the largest
    paper = paper_case("paper_a")
    plan = plan_actuated(paper.robot.plant, build(StudyController.FUZZY, paper), None, 1.0)
    assert (plan.step, plan.integrator) == (5e-5, Integrator.RK4)  # the paper's step


def test_the_study_builds_only_what_it_was_asked_for():
    """A kind that is neither a StudyController nor a UserController is refused by name
    (nothing falls back to another law); a UserController builds its own class."""
    case = paper_case("paper_a")
    with pytest.raises(ActuationConfigError, match="controller"):
        build("ct", case)
    ctrl = build(_user_pid(), case)
    assert type(ctrl).__name__ == "DecentralizedPID"
    assert list(ctrl.to_dict()["kp"]) == [300.0] * case.robot.plant.n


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
