"""``modarm sweep``: the same controller on many generated assemblies, on Dask.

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

from modarm.commands._library import add_modules_option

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


def add_dask_options(parser: argparse.ArgumentParser) -> None:
    """--scheduler, --connect-timeout, --workers: the Dask cluster of
    :func:`modarm.sweep.engine.connect` (modarm sweep, modarm benchmark, modarm study deploy).
    """
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of an existing Dask scheduler (default: a LocalCluster on this machine)",
    )
    parser.add_argument(
        "--connect-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="time to wait for --scheduler before giving up [s]",
    )
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")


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


def add_controller_options(parser: argparse.ArgumentParser, verb: str) -> None:
    """``--controller NAME`` (repeatable) and ``--param NAME=VALUE``: more controllers for
    the command, with the parameters of their constructors; ``verb`` is what the command
    does with them in the help (the sweep runs them, the robustness study studies them)."""
    parser.add_argument(
        "--controller",
        action="append",
        default=[],
        metavar="NAME",
        help=f"also {verb} this controller (repeatable): a built-in (pid, ...), an installed "
        "plugin (entry-point group modarm.controllers), FILE.py:Class or module:Class",
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter of the --controller controllers' constructors (repeatable; "
        "comma-separated values are per joint)",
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


def _tasks(args: argparse.Namespace) -> list:
    from modarm.errors import SweepConfigError
    from modarm.sweep.generator import enumerate_assemblies, generate_assemblies
    from modarm.sweep.inventory import load_inventory
    from modarm.sweep.runs import ControllerKind, RunParams, RunTask

    if not args.inventory:
        raise SweepConfigError("--inventory is required to run a sweep")
    if args.enumerate == (args.count is not None):
        raise SweepConfigError("give exactly one of --count N and --enumerate")
    settle = args.settle if args.settle is not None else 0.5 * args.duration
    kinds = [ControllerKind.FUZZY]
    if args.baselines:
        kinds += [ControllerKind.PD, ControllerKind.CT]
    from modarm.control import registry

    own = tuple(registry.parse_params(args.param).items())
    builtin = {k.value: k for k in ControllerKind}
    named = []
    for name in args.controller:
        registry.resolve(name)  # a named error before anything is submitted
        named.append(builtin.get(name, name))
    common = {"duration": args.duration, "dt": args.dt, "settle_time": settle}
    params = [RunParams(controller=k, **common) for k in kinds]
    params += [RunParams(controller=k, controller_params=own, **common) for k in named]
    kinds += named
    from modarm.modules.library import ModuleLibrary

    inventory = load_inventory(_inventory_path(args.inventory))
    library = ModuleLibrary.load(inventory.library_path(args.modules))
    if args.enumerate:
        assemblies = list(enumerate_assemblies(inventory, library=library))
    else:
        assemblies = generate_assemblies(inventory, args.count, args.seed, library=library)
    dofs = sorted({a.dof for a in assemblies})
    print(
        f"{len(assemblies)} assemblies ({dofs[0]} to {dofs[-1]} DOF) from inventory "
        f"'{inventory.name}', {len(kinds)} controller(s): {len(assemblies) * len(kinds)} runs"
    )
    # what differs from `modarm simulate`'s defaults, named
    base = "; pd and computed_torque with the fair gains" if args.baselines else ""
    print(
        f"controllers: paper (the fuzzy law, paper parameters){base}; errors over "
        f"t >= {settle:g} s of {args.duration:g} s runs (--settle; simulate uses [T/4, T])"
    )
    # the module library travels with every task: workers need no copy of the client's files
    from modarm.sweep.bundle import LibraryBundle

    bundle = LibraryBundle.from_library(library)
    # every assembly with the paper controller first, then the baselines
    return [RunTask(a.name, a.dof, a.spec_yaml, p, bundle) for p in params for a in assemblies]


def _tolerance(args: argparse.Namespace) -> float:
    return REPORT_TOLERANCE if args.tolerance is None else args.tolerance


def _report(db: Path, plot: str | None, tolerance: float) -> None:
    from modarm.errors import SweepConfigError
    from modarm.sweep.report import format_table, plot_error_histogram, summary_rows
    from modarm.sweep.store import ResultStore

    if not db.is_file():
        raise SweepConfigError("results database not found; run a sweep first", source=str(db))
    with ResultStore(db) as store:
        rows = store.rows()
    print(format_table(summary_rows(rows, tolerance=tolerance), tolerance=tolerance))
    out = Path(plot) if plot else db.with_name(f"{db.stem}_errors.png")
    print(f"wrote {plot_error_histogram(rows, out)}")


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
    from modarm.sweep.engine import connect, run_sweep
    from modarm.sweep.runs import controller_name, public_name
    from modarm.sweep.store import ResultStore
    from modarm.sweep.work import control_work

    db = Path(args.db)
    if args.inventory is None and args.count is None and not args.enumerate and args.report:
        _report(db, args.plot, _tolerance(args))  # report only
        return 0
    tasks = _tasks(args)
    with (
        connect(args.scheduler, workers=args.workers, timeout=args.connect_timeout) as client,
        ResultStore(db) as store,
    ):

        def progress(task, result, recorded):
            status = result.status.value
            print(
                f"[{recorded}] {task.assembly} "
                f"{public_name(controller_name(task.params.controller))}: {status}"
                f" ({result.wall_time:.1f} s)",
                file=sys.stderr,
                flush=True,
            )

        outcome = run_sweep(
            tasks,
            control_work,
            store,
            client,
            retry_failed=args.retry_failed,
            on_record=progress,
        )
    print(
        f"{outcome.total} runs: {outcome.skipped} already in {db}, {outcome.recorded} recorded "
        f"({outcome.done} done, {outcome.failed} failed)"
    )
    if args.report:
        _report(db, args.plot, _tolerance(args))
    return 0
