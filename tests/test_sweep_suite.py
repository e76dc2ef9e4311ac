"""``modarm sweep`` is a suite of the benchmark engine: its options, and its numbers.

The sweep the command builds (:func:`modarm.commands.sweep.sweep_suite`) is checked field by
field, then run cell by cell in this process with the engine's own worker tasks
(:func:`~modarm.benchmark.work.plan_task`, :func:`~modarm.benchmark.work.run_task`; no
cluster) against the sweep's former run, written out here as it was: the assembly on
:func:`~modarm.control.trajectories.default_reference` (amplitude 0.3, margin 0.1), the
fuzzy law with the paper's parameters and the baselines with the fair gains, RK4 at --dt or
the planned step, errors after --settle, divergence beyond 3 rad, a 1 kHz record, composed
by :func:`~modarm.sim.composition.compose_run` with the case made by hand.

* The sweep's one task starts where the former sweep started (q0 = ``reference``: at
  rest on y_r(0)): every cell equals the former run, max |e|, RMS e, peak command,
  divergence, step, integrator and the simulated time (to 1e-12, in fact bit for bit).
* The same suite on the default task, ``modarm simulate``'s case, which starts 0.1 rad
  off the reference (:func:`modarm.sim.experiments.default_case`), equals the former run
  started there: the start is the only difference between the two.
"""

from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np
import pytest

from modarm.benchmark.context import install
from modarm.benchmark.prepare import prepare_suite
from modarm.benchmark.suite import TaskEntry
from modarm.benchmark.work import plan_task, run_task
from modarm.commands import sweep as sweep_command

TINY = """\
name: tiny
modules: {joint_m: 2, link_m_200: 1}
dof: [2, 2]
twists_deg: [0]
"""


def _args(inventory, *extra) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    sweep_command.add_arguments(parser)
    argv = ["--inventory", str(inventory), "--count", "2", "--seed", "1", "--baselines"]
    return parser.parse_args([*argv, "--duration", "0.2", "--settle", "0.1", *extra])


@pytest.fixture
def tiny(tmp_path):
    f = tmp_path / "tiny.yaml"
    f.write_text(TINY)
    return f


def test_the_sweep_suite_holds_the_sweeps_settings(tiny):
    from modarm.control import ControllerKind, GainSet
    from modarm.sim.config import Backend, Integrator

    suite, inventory = sweep_command.sweep_suite(_args(tiny, "--controller", "pid"))
    assert inventory.name == "tiny"
    prepared = prepare_suite(suite)
    assert [c.name for c in prepared.controllers] == ["fuzzy", "pd", "ct", "pid"]
    assert len(prepared.cells) == 2 * 4
    for cell in prepared.cells:
        o = cell.options
        assert (o.duration, o.settle, o.max_error) == (0.2, 0.1, 3.0)
        assert (o.step, o.integrator, o.backend) == (None, Integrator.AUTO, Backend.FAST)
        assert o.profile.is_ideal and o.trajectory is None and o.q0 == "reference"
        if o.controller is not ControllerKind.FUZZY:
            assert o.gains is GainSet.FAIR
    suite, _ = sweep_command.sweep_suite(_args(tiny, "--dt", "1e-4"))
    o = prepare_suite(suite).cells[0].options
    assert (o.step, o.integrator) == (1e-4, Integrator.RK4)
    # --controller pd beside --baselines is the same run: once
    suite, _ = sweep_command.sweep_suite(_args(tiny, "--controller", "pd"))
    assert [c.name for c in suite.controllers] == ["fuzzy", "pd", "ct"]


def _former_run(robot, cell, offset: float):
    """The former sweep's run of ``cell``'s controller on ``robot``, started ``offset``
    [rad] off the reference (clipped to the limits, as simulate's default case)."""
    from modarm.control.trajectories import default_reference
    from modarm.plant.joint_limits import joint_limits
    from modarm.sim.composition import RunOptions, compose_run
    from modarm.sim.experiments import Case

    o = cell.options
    options = RunOptions(
        controller=o.controller,
        controller_params=o.controller_params,
        gains=o.gains,
        duration=0.2,
        step=o.step,
        integrator=o.integrator,
        backend=o.backend,
        record_rate=1000.0,
        progress=False,
        settle=0.1,
        max_error=3.0,
    )
    plant = robot.plant
    ref = default_reference(plant.lower_limits, plant.upper_limits, amplitude=0.3, margin=0.1)
    q0 = ref.evaluate(0.0)[0]
    if offset:
        lim = joint_limits(plant)
        q0 = np.clip(q0 + offset, lim.lower, lim.upper)
    case = Case(robot.name, robot, ref, q0, np.zeros(plant.n))
    composed = compose_run(robot, options, case=case)
    res, err = composed.run()
    m = res.metrics()
    peak = [v for v in m["peak_tau"] if math.isfinite(v)]
    return {
        "max_abs_e": float(max(m["max_abs_e"])),
        "rms_e": float(math.sqrt(np.mean(np.square(m["rms_e"])))),
        "peak_tau_cmd": float(max(peak)),
        "diverged": err is not None,
        "sim_time": float(res.t[-1]),
        "step": float(composed.plan.step),
        "integrator": composed.plan.integrator.value,
    }


def _run_cells(prepared) -> dict:
    install(prepared.context)
    digest = prepared.context.digest
    out = {}
    for cell in prepared.cells:
        planned = plan_task(digest, cell)
        assert planned.ok and not planned.value.problems, planned.error
        done = run_task(digest, cell, planned.value.plan)
        assert done.ok, done.error
        out[cell.key] = (cell, done.value)
    return out


def _same(new: dict, old: dict) -> None:
    for k in ("diverged", "step", "integrator"):
        assert new[k] == old[k], k
    for k in ("max_abs_e", "rms_e", "peak_tau_cmd", "sim_time"):
        assert new[k] == pytest.approx(old[k], rel=1e-12, abs=0.0), k


@pytest.mark.parametrize("dt", [None, 1e-4])
def test_the_sweeps_cells_are_its_former_runs(tiny, dt):
    extra = () if dt is None else ("--dt", repr(dt))
    suite, _ = sweep_command.sweep_suite(_args(tiny, *extra))
    prepared = prepare_suite(suite)
    robots = {a.name: a.robot for a in prepared.assemblies.assemblies}
    for cell, metrics in _run_cells(prepared).values():
        assert cell.options.q0 == "reference"
        _same(metrics, _former_run(robots[cell.assembly], cell, offset=0.0))
    # the same suite on the default task (0.1 rad off the reference)
    default = prepare_suite(dataclasses.replace(suite, tasks=(TaskEntry("default", "t"),)))
    for cell, metrics in _run_cells(default).values():
        _same(metrics, _former_run(robots[cell.assembly], cell, offset=0.1))


def test_q0_reference_is_a_suite_task_and_a_simulate_option(tmp_path):
    from modarm.benchmark.suite import load_suite
    from modarm.commands import simulate
    from modarm.errors import OptionError

    f = tmp_path / "s.yaml"
    f.write_text("suite: s\nduration: 0.2\nassemblies: [paper_b]\n"
                 "tasks: [default, {name: on_ref, q0: reference}]\n")  # fmt: skip
    cells = {c.task: c for c in prepare_suite(load_suite(f)).cells}
    assert cells["default"].options.q0 is None and cells["on_ref"].options.q0 == "reference"
    assert cells["default"].key != cells["on_ref"].key
    argv = cells["on_ref"].command("paper_b")
    assert argv[argv.index("--q0") + 1] == "reference"
    parser = argparse.ArgumentParser()
    simulate.add_arguments(parser)
    assert simulate.options_from_args(parser.parse_args(argv)).q0 == "reference"
    assert simulate.options_from_args(parser.parse_args(["x", "--q0", "1", "2"])).q0 == (1.0, 2.0)
    with pytest.raises(OptionError, match="alone"):
        simulate.options_from_args(parser.parse_args(["x", "--q0", "reference", "1"]))
    with pytest.raises(SystemExit):
        parser.parse_args(["x", "--q0", "nowhere"])
    # on a paper assembly: the paper's reference, started on it instead of at [2, 2]
    from modarm.assembly.robot import load_robot
    from modarm.sim.experiments import robot_case
    from modarm.util.paths import ASSEMBLIES_DIR

    robot = load_robot(ASSEMBLIES_DIR / "paper_b.yaml")
    case = robot_case(robot, None, 1.0, "reference", source="paper_b")
    np.testing.assert_array_equal(case.q0, case.reference.evaluate(0.0)[0])
    assert robot_case(robot, None, 1.0, None, source="paper_b").q0.tolist() == [2.0, 2.0]


def test_a_computed_torque_cell_follows_the_linear_error_dynamics(tiny):
    """Computed torque cancels M, C, G and friction exactly: e'' + Kd e' + Kp e = 0 with
    e(0) = 0 and e'(0) = -yd_r(0) (the sweep's run starts at rest on the reference), so
    e(t) = e'(0) (exp(s1 t) - exp(s2 t)) / (s1 - s2), s1,2 the roots of s^2 + Kd s + Kp;
    the cell's max |e| and RMS e over [0.5, 1] s (every step of RK4 at 1e-4 s) are those."""
    from modarm.control import GainSet, baseline_gains
    from modarm.control.trajectories import default_reference

    parser = argparse.ArgumentParser()
    sweep_command.add_arguments(parser)
    argv = ["--inventory", str(tiny), "--count", "2", "--seed", "1", "--baselines"]
    args = parser.parse_args([*argv, "--duration", "1.0", "--settle", "0.5", "--dt", "1e-4"])
    suite, _ = sweep_command.sweep_suite(args)
    prepared = prepare_suite(dataclasses.replace(suite, controllers=suite.controllers[2:]))
    assert [c.name for c in prepared.controllers] == ["ct"]
    kp, kd = baseline_gains(GainSet.FAIR)
    s1, s2 = np.roots([1.0, kd, kp])
    t = np.arange(5000, 10001) * 1e-4  # the metrics use every step of the window
    robots = {a.name: a.robot for a in prepared.assemblies.assemblies}
    cells = _run_cells(prepared).values()
    assert len(cells) == 2
    for cell, m in cells:
        plant = robots[cell.assembly].plant
        ref = default_reference(plant.lower_limits, plant.upper_limits, amplitude=0.3, margin=0.1)
        ed0 = -ref.evaluate(0.0)[1]
        e = np.real(np.outer((np.exp(s1 * t) - np.exp(s2 * t)) / (s1 - s2), ed0))
        assert not m["diverged"] and (m["step"], m["integrator"]) == (1e-4, "rk4")
        assert m["max_abs_e"] == pytest.approx(np.abs(e).max(), rel=1e-5)
        assert m["rms_e"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-5)
