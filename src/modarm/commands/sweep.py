"""``modarm sweep``: the same controller on many generated assemblies, on Dask.

A shorthand of the benchmark engine (:mod:`modarm.benchmark`): the sweep is the suite
:func:`sweep_suite` builds (the inventory's generated family x the controllers x the
ideal profile x one task, the default reference from rest on it), run by
:func:`modarm.benchmark.engine.engine_session` into its results store; ``--report``
summarises the store by controller and DOF.

Example (200 random assemblies, 2 to 7 DOF, paper controller and baselines)::

    modarm sweep --inventory inventories/default.yaml --count 200 --seed 1 \
        --db results/sweep.sqlite --baselines --report

Everything that can be wrong with the input (inventory, DOF range, run
parameters, scheduler address) is checked before any run is submitted.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from modarm.commands._options import (
    add_controller_options,
    add_dask_options,
    add_modules_option,
)

REPORT_TOLERANCE = 0.05
"""Max error [rad] counted as converged in the report unless --tolerance says otherwise."""

NAME = "sweep"
HELP = "run the controller on many generated assemblies (Dask) and store the results (SQLite)"
EXAMPLES = (
    "modarm sweep --inventory default --count 20 --db results/sweep.sqlite",
    "modarm sweep --inventory inventories/default.yaml --count 200 --seed 1 --baselines --report",
    "modarm sweep --report --db results/sweep.sqlite",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    _assembly_options(parser)
    _engine_options(parser)
    _run_options(parser)
    _report_options(parser)


def _assembly_options(parser: argparse.ArgumentParser) -> None:
    """--inventory, --modules, --count, --enumerate, --seed: the generated assemblies."""
    parser.add_argument(
        "--inventory",
        metavar="INVENTORY",
        help="required to run a sweep: an inventory YAML file or a shipped inventory's name "
        "(default, the one in inventories/); --report alone reads --db only",
    )
    add_modules_option(parser)
    parser.add_argument(
        "--count", type=int, metavar="N", help="number of random assemblies (or --enumerate)"
    )
    parser.add_argument(
        "--enumerate",
        action="store_true",
        help="every valid assembly of a small inventory instead of --count",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the assembly generator")


def _engine_options(parser: argparse.ArgumentParser) -> None:
    """--db, --scheduler, --connect-timeout, --workers."""
    parser.add_argument(
        "--db",
        default="results/sweep.sqlite",
        metavar="FILE.sqlite",
        help="SQLite results file (runs already in it are skipped)",
    )
    add_dask_options(parser)


def _run_options(parser: argparse.ArgumentParser) -> None:
    """--duration, --dt, --settle, the controllers and --retry-failed: each run."""
    parser.add_argument(
        "--duration", type=float, default=10.0, metavar="T", help="simulated time per run [s]"
    )
    from modarm.sim.step_plan import step_argument

    parser.add_argument(
        "--dt",
        "--step",
        dest="dt",
        type=step_argument,
        default=None,
        metavar="H",
        help="integration step [s], or auto (the default): step and integrator chosen per run "
        "from the assembly's stability estimate (modarm.sim.step_plan); a number runs RK4",
    )
    parser.add_argument(
        "--settle",
        type=float,
        default=None,
        metavar="T",
        help="errors are measured after this time [s] (default: duration / 2)",
    )
    parser.add_argument(
        "--baselines", action="store_true", help="also run the PD and computed-torque baselines"
    )
    add_controller_options(parser, "run")
    parser.add_argument(
        "--retry-failed", action="store_true", help="re-run runs recorded as failed"
    )


def _report_options(parser: argparse.ArgumentParser) -> None:
    """--report, --plot, --tolerance."""
    parser.add_argument(
        "--report",
        action="store_true",
        help="print the summary table and write the error histogram",
    )
    parser.add_argument(
        "--plot", metavar="FILE.png", help="histogram of --report (default: <db stem>_errors.png)"
    )
    parser.add_argument(
        "--tolerance",
        type=float,
        default=None,
        metavar="RAD",
        help="max error counted as converged in the report [rad] (default: 0.05)",
    )


def _inventory_path(name: str) -> Path:
    """An inventory file, or the name of a shipped one (``default``)."""
    from modarm.util.paths import INVENTORIES_DIR

    path = Path(name)
    shipped = INVENTORIES_DIR / f"{name}.yaml"
    return shipped if not path.exists() and shipped.is_file() else path


SUITE_NAME = "sweep"
"""The name of the suite a sweep runs (the store's ``suite`` column; not part of a key)."""

MAX_ERROR = 3.0
"""The sweep's divergence bound on |q - y_r| [rad] (the benchmark's default is 2 pi)."""

RECORD_RATE = 1000.0
"""[Hz] of the record each run keeps (metrics are computed at every step regardless)."""

TASK_NAME = "on_reference"
"""The sweep's one task: the default reference, each run starting at rest on it."""


def _check_run(args: argparse.Namespace) -> None:
    """--duration, --dt and --settle, checked before the suite is built (a suite made in
    code skips the suite file's form checks)."""
    import math

    from modarm.errors import SweepConfigError

    for name, value in (("duration", args.duration), ("dt", args.dt)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise SweepConfigError(f"run parameter '{name}' must be finite and > 0, got {value}")
    if args.dt is not None and args.dt >= args.duration:
        raise SweepConfigError(
            f"dt = {args.dt} s must be smaller than duration = {args.duration} s"
        )
    if args.settle is not None and not (0.0 <= args.settle < args.duration):
        raise SweepConfigError(
            f"settle_time = {args.settle} s must be in [0, duration = {args.duration}) s"
        )


def _controller_entries(args: argparse.Namespace) -> list:
    """The paper's controller, the baselines (fair gains), then each --controller with
    the --param parameters, named by its label (``pid[kp=5]``); a repeat runs once."""
    from modarm.benchmark.suite import ControllerEntry
    from modarm.control import registry
    from modarm.sim.experiments import ControllerChoice, controller_kind

    entries = {"fuzzy": ControllerEntry("fuzzy", "fuzzy", "the paper's controller")}
    if args.baselines:
        for name in ("pd", "ct"):
            entries[name] = ControllerEntry(name, name, "--baselines")
    own = tuple(registry.parse_params(args.param).items())
    for i, name in enumerate(args.controller):
        spec = name
        path, sep, attr = name.rpartition(":")
        if sep and path.endswith(".py"):  # FILE.py:Class from the current folder
            spec = f"{Path(path).resolve()}:{attr}"
        label = ControllerChoice(controller_kind(name), None, own).label
        entries.setdefault(label, ControllerEntry(label, spec, f"--controller[{i}]", params=own))
    return list(entries.values())


def sweep_suite(args: argparse.Namespace):
    """The sweep as a suite of the benchmark engine (:mod:`modarm.benchmark`), and its
    inventory: the inventory's generated family x the controllers x the ideal profile x
    one task, :data:`TASK_NAME` (the default reference, starting at rest on it: q0 =
    ``reference``), runs of --duration s, errors after --settle (default half the
    duration), RK4 at --dt or the planned step and integrator, divergence beyond
    :data:`MAX_ERROR`.

    Raises:
        SweepConfigError: no --inventory, not exactly one of --count and --enumerate, a
            run parameter out of range, an inventory that does not load.
    """
    from modarm.benchmark.suite import (
        AssemblyEntry,
        FamilyEntry,
        ProfileEntry,
        Suite,
        SuiteOptions,
        TaskEntry,
    )
    from modarm.errors import SweepConfigError
    from modarm.sim.experiments import ON_REFERENCE
    from modarm.sweep.inventory import load_inventory

    if not args.inventory:
        raise SweepConfigError("--inventory is required to run a sweep")
    if args.enumerate == (args.count is not None):
        raise SweepConfigError("give exactly one of --count N and --enumerate")
    _check_run(args)
    path = _inventory_path(args.inventory).resolve()
    inventory = load_inventory(path)  # its own named errors, before anything else
    family = FamilyEntry(str(path), args.count, bool(args.enumerate), args.seed)
    suite = Suite(
        name=SUITE_NAME,
        assemblies=(AssemblyEntry(str(path), "--inventory", family=family),),
        controllers=tuple(_controller_entries(args)),
        profiles=(ProfileEntry("ideal", "ideal", "the ideal profile"),),
        tasks=(TaskEntry(TASK_NAME, "the sweep's task", q0=ON_REFERENCE),),
        duration=args.duration,
        settle=args.settle if args.settle is not None else 0.5 * args.duration,
        description=f"modarm sweep of inventory '{inventory.name}'",
        modules=tuple(str(Path(m).resolve()) for m in args.modules),
        options=SuiteOptions(
            step=args.dt,
            integrator="auto" if args.dt is None else "rk4",
            max_error=MAX_ERROR,
            record_rate=RECORD_RATE,
        ),
    )
    return suite, inventory


def _announce(prepared, inventory, baselines: bool) -> None:
    """The sweep's size and what differs from ``modarm simulate``'s defaults."""
    s = prepared.suite
    dofs = sorted({a.dof for a in prepared.assemblies.assemblies})
    print(
        f"{len(prepared.assemblies.assemblies)} assemblies ({dofs[0]} to {dofs[-1]} DOF) from "
        f"inventory '{inventory.name}', {len(prepared.controllers)} controller(s): "
        f"{len(prepared.cells)} runs"
    )
    base = "; pd and computed_torque with the fair gains" if baselines else ""
    print(
        f"controllers: fuzzy (the paper's law and parameters){base}; errors over "
        f"t >= {s.settle:g} s of {s.duration:g} s runs (--settle; simulate uses [T/4, T]), "
        "each starting on the reference (simulate: 0.1 rad off it)"
    )


def _tolerance(args: argparse.Namespace) -> float:
    return REPORT_TOLERANCE if args.tolerance is None else args.tolerance


def _report(db: Path, plot: str | None, tolerance: float) -> None:
    from modarm.benchmark.dof_report import dof_error_histogram, dof_summary, dof_table
    from modarm.benchmark.store import ResultStore
    from modarm.benchmark.table import markdown_table
    from modarm.errors import SweepConfigError

    if not db.is_file():
        raise SweepConfigError("results database not found; run a sweep first", source=str(db))
    with ResultStore(db) as store:
        rows = store.rows()
    print(markdown_table(dof_table(dof_summary(rows, tolerance), tolerance)), end="")
    out = Path(plot) if plot else db.with_name(f"{db.stem}_errors.png")
    print(f"wrote {dof_error_histogram(rows, out)}")


def check_needs(args: argparse.Namespace) -> None:
    """Refuse an option that would be ignored, naming the option it needs.

    Raises:
        OptionNeedsError: ``--param`` without ``--controller``, ``--plot`` or
            ``--tolerance`` without ``--report``.
    """
    from modarm.errors import OptionNeedsError

    if args.param and not args.controller:
        raise OptionNeedsError("--param", args.param[0], "--controller NAME")
    if not args.report:
        for option, value in (("--plot", args.plot), ("--tolerance", args.tolerance)):
            if value is not None:
                raise OptionNeedsError(option, value, "--report")


def run(args: argparse.Namespace) -> int:
    check_needs(args)
    db = Path(args.db)
    if args.inventory is None and args.count is None and not args.enumerate and args.report:
        _report(db, args.plot, _tolerance(args))  # report only
        return 0
    from modarm.benchmark.engine import engine_session
    from modarm.benchmark.prepare import prepare_suite

    suite, inventory = sweep_suite(args)
    prepared = prepare_suite(suite)  # every name and assembly checked here, nothing runs
    _announce(prepared, inventory, args.baselines)
    from modarm.benchmark.store import rows_without_suite

    former = rows_without_suite(db)
    if former:
        print(
            f"note: {db} holds {former} run(s) of the former sweep engine; their keys are not "
            "the benchmark engine's, so they are not resumed, and --report counts them too "
            "(give a new --db to keep the two apart)"
        )

    def progress(cell, outcome, recorded):
        wall = sum(v for k, v in outcome.timings.items() if k != "cpu")
        print(
            f"[{recorded}] {cell.assembly} {cell.controller}: "
            f"{'done' if outcome.ok else 'failed'} ({wall:.1f} s)",
            file=sys.stderr,
            flush=True,
        )

    with engine_session(
        db, args.scheduler, workers=args.workers, timeout=args.connect_timeout
    ) as session:
        outcome, _ = session.run(prepared, retry_failed=args.retry_failed, on_record=progress)
    print(
        f"{outcome.total} runs: {outcome.skipped} already in {db}, {outcome.recorded} recorded "
        f"({outcome.done} done, {outcome.failed} failed)"
    )
    if args.report:
        _report(db, args.plot, _tolerance(args))
    return 0
