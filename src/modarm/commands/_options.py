"""The option sets several sub-commands share, each spelled once.

* :func:`add_modules_option`: ``--modules DIR``, the module folders a command searches
  first (every command that reads an assembly);
* :func:`add_duration_and_step`: ``--duration`` and ``--step`` of a run (``simulate``,
  ``reproduce``);
* :func:`add_configs_option`: ``--configs``, the paper configurations (``reproduce``,
  ``study attenuation``);
* :func:`add_dask_options`: ``--scheduler``, ``--connect-timeout``, ``--workers``, the Dask
  cluster (``sweep``, ``benchmark``, the studies);
* :func:`add_engine_options`: the Dask options and ``--retry-failed``, the benchmark
  engine's (``benchmark``, ``study robustness``, ``study deploy``);
* :func:`add_controller_options`: ``--controller NAME`` and ``--param NAME=VALUE``, more
  controllers with their constructors' parameters (``sweep``, ``study robustness``).
"""

from __future__ import annotations

import argparse

MODULES_HELP = (
    "a folder of your own module files, searched before the assembly's library: list "
    "(or MODARM_MODULES and the shipped library); repeatable, in search order"
)


def add_modules_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--modules DIR`` (repeatable; ``args.modules`` is a list, empty by default).

    The search path it extends is :mod:`modarm.modules.search_path`'s (then the file's
    ``library:`` list, or ``MODARM_MODULES`` and the shipped library).
    """
    parser.add_argument("--modules", action="append", default=[], metavar="DIR", help=MODULES_HELP)


def add_duration_and_step(parser: argparse.ArgumentParser, step_help: str) -> None:
    """``--duration`` [s] (default 20) and ``--step`` [s] or ``auto`` (default, None)."""
    from modarm.sim.step_plan import step_argument

    parser.add_argument("--duration", type=float, default=20.0, metavar="T", help="run time [s]")
    parser.add_argument("--step", type=step_argument, default=None, metavar="H", help=step_help)


def add_configs_option(parser: argparse.ArgumentParser) -> None:
    """``--configs``: the paper configurations to run (all of them by default)."""
    from modarm.sim.experiments import PAPER_CONFIGS

    parser.add_argument(
        "--configs",
        nargs="+",
        choices=PAPER_CONFIGS,
        default=list(PAPER_CONFIGS),
        help="the paper configurations to run",
    )


def add_dask_options(parser: argparse.ArgumentParser) -> None:
    """--scheduler, --connect-timeout, --workers: the Dask cluster of
    :func:`modarm.benchmark.cluster.connect`."""
    from modarm.benchmark.cluster import DEFAULT_CONNECT_TIMEOUT

    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of an existing Dask scheduler (default: a LocalCluster on this machine)",
    )
    parser.add_argument(
        "--connect-timeout",
        type=float,
        default=DEFAULT_CONNECT_TIMEOUT,
        metavar="S",
        help="time to wait for --scheduler before giving up [s]",
    )
    parser.add_argument("--workers", type=int, default=2, help="local worker processes")


def add_engine_options(parser: argparse.ArgumentParser) -> None:
    """The options of :func:`modarm.commands.benchmark.run_prepared`: the Dask cluster's
    (:func:`add_dask_options`) and --retry-failed."""
    add_dask_options(parser)
    parser.add_argument(
        "--retry-failed", action="store_true", help="re-run cells recorded as failed"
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
