"""``modarm study deploy``: the paper's law and its sampled-data design on real drives.

Runs the shipped suite ``benchmarks/deploy-v1.yaml`` with the benchmark engine (exactly
``modarm benchmark benchmarks/deploy-v1.yaml``: the SQLite store, resumable, and its
report), then writes ``DIR/deploy.md``: the deployment table of
:mod:`modarm.sampled.deploy` (per assembly x drive at 1 kHz with the one-period delay: max
|e| after settling and the time at the torque limit of every controller, the design's
continuous-time run, its three bars, and the assembly's kappa_m against the design's
kappa_bar), and the HEBI kits' reflected-inertia
sensitivity (the suite's ``hebi`` cells on the kits with N^2 J_m, for each ``--hebi-rotor``
J_m), and prints them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

NAME = "deploy"
HELP = "the paper's law and its sampled-data design on real drives (1 kHz, delay)"
EXAMPLES = (
    "modarm study deploy",
    "modarm study deploy --report",
    "modarm study deploy --suite my-deploy.yaml --hebi-rotor 3e-7",
    "modarm study deploy --assemblies paper_a paper_b --hebi-rotor --guarantees paper_a",
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from modarm.commands._options import add_engine_options
    from modarm.sampled.drives import HEBI_MOTOR_INERTIA

    parser.add_argument(
        "--suite", help="the suite file (default: the shipped benchmarks/deploy-v1.yaml)"
    )
    parser.add_argument("--db", help="SQLite results store (default results/<suite>.sqlite)")
    parser.add_argument(
        "--out", help="report folder (default results/<suite>); deploy.md is written there"
    )
    parser.add_argument(
        "--assemblies",
        nargs="+",
        metavar="NAME",
        help="only these assemblies (shipped names, example:NAME; same cells, same store)",
    )
    parser.add_argument(
        "--guarantees",
        nargs="*",
        metavar="NAME",
        help="also re-evaluate eq. (44) and (43) on the fuzzy and design runs of these "
        "assemblies and on the design's continuous-time runs (each run again, recorded at "
        "every step; default with no name: paper_a)",
    )
    add_engine_options(parser)
    parser.add_argument(
        "--report",
        action="store_true",
        help="the tables from the store only (the suite is not run)",
    )
    lo, hi = HEBI_MOTOR_INERTIA
    parser.add_argument(
        "--hebi-rotor",
        type=float,
        nargs="*",
        default=[lo, (lo * hi) ** 0.5, hi],
        metavar="J_M",
        help="motor inertias J_m [kg.m^2] of the HEBI kits' sensitivity rows (reflected "
        "N^2 J_m; the default is the ASSUMED range of modarm.sampled.drives and its middle); "
        "none: no sensitivity rows",
    )


def run(args: argparse.Namespace) -> int:
    from modarm.benchmark.prepare import prepare_suite
    from modarm.benchmark.store import ResultStore
    from modarm.commands import benchmark
    from modarm.errors import SuiteError
    from modarm.sampled import deploy
    from modarm.util.atomic import write_atomic

    suite_file = Path(args.suite) if args.suite else deploy.suite_path()
    names = tuple(args.assemblies) if args.assemblies else None
    suite = deploy.load_deploy_suite(suite_file, names)
    db = Path(args.db) if args.db else Path("results") / f"{suite.name}.sqlite"
    out = Path(args.out) if args.out else Path("results") / suite.name
    prepared = prepare_suite(suite)
    bench_args = argparse.Namespace(
        db=str(db),
        out=str(out),
        scheduler=args.scheduler,
        workers=args.workers,
        connect_timeout=args.connect_timeout,
        retry_failed=args.retry_failed,
        check=False,
        report=args.report,
    )
    code = benchmark.run_prepared(prepared, bench_args)
    if code:
        return code
    if not db.is_file():
        raise SuiteError("no results store; run the suite first", source=str(db))
    with ResultStore(db) as store:
        rows = store.rows(c.key for c in prepared.cells)
    entries = deploy.suite_entries(prepared, rows)
    table = deploy.deploy_rows(entries, deploy.suite_couplings(prepared))
    text = [
        f"# {suite.name}: the paper's law on real drives",
        "",
        f"`modarm study deploy` ({suite_file.name}): max |e| over t >= settle and all joints "
        "[rad] (max over joints of the time the command spent beyond its torque limit [s]).",
        "",
        deploy.table_markdown(table),
        "",
        deploy.bars_summary(table),
        "",
    ]

    def say(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    if args.hebi_rotor:
        rot = deploy.rotor_rows(prepared, entries, args.hebi_rotor, announce=say)
        if rot:
            text += [
                "HEBI kits under `hebi`, the actuators given the reflected inertia N^2 J_m "
                "(N: HEBI's gear ratios, modarm.sampled.drives.HEBI_SOURCE; J_m ASSUMED):",
                "",
                deploy.rotor_markdown(rot),
                "",
            ]
    if args.guarantees is not None:
        from modarm.sampled import guarantees as G

        which = tuple(args.guarantees) or ("paper_a",)
        gsuite = deploy.load_deploy_suite(suite_file, which)
        grows = G.guarantee_rows(prepare_suite(gsuite), deploy.DRIVES, announce=say)
        text += [
            f"The paper's guarantees on these runs (eq. 44 on [{G.WINDOW_START:g} s, T], "
            "AVERAGE split; eq. 43: the fraction of the window inside its residual set):",
            "",
            G.guarantee_markdown(grows),
            "",
        ]
    body = "\n".join(text)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "deploy.md"
    write_atomic(path, body + "\n")
    print(body)
    print(f"wrote {path}")
    return 0
