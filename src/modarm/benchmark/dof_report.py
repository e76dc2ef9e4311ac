"""A whole results store by controller and DOF (``modarm sweep --report``): the summary
:func:`dof_summary` (:class:`DofSummary` per controller and DOF), its table
:func:`dof_table` (written by :func:`~modarm.benchmark.table.markdown_table`) and the error
histogram :func:`dof_error_histogram`; rows of the sweep's former engine are read under
the one controller names (:data:`FORMER_NAMES`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modarm.benchmark.store import RunRow, RunStatus
from modarm.benchmark.table import Table

FORMER_NAMES = {"paper": "fuzzy", "computed_torque": "ct"}
"""Controller names the sweep's former engine stored, and their one name (it stored a
controller of the registry as ``plugin:NAME``): a database it wrote reports under the
names the suites write."""


def controller_name(stored: str) -> str:
    """The one name of a stored controller name (:data:`FORMER_NAMES`, ``plugin:`` removed)."""
    return FORMER_NAMES.get(stored, stored.removeprefix("plugin:"))


@dataclass(frozen=True)
class DofSummary:
    """One line of :func:`dof_summary` (errors in [rad], NaN when no run finished).

    Attributes:
        runs: rows of the (controller, DOF) group, done and failed; ``failed``: those
            that raised; ``diverged``: done rows that diverged.
        converged: fraction of all its runs that finished, did not diverge and whose max
            error after settling is at most the tolerance [rad].
        median, p95: median and 95th percentile (numpy's linear interpolation) of the
            max error after settling over the finished, non-diverged runs [rad].
    """

    controller: str
    dof: int
    runs: int
    failed: int
    diverged: int
    converged: float
    median: float
    p95: float


def dof_summary(rows: Sequence[RunRow], tolerance: float) -> list[DofSummary]:
    """The rows of a results store by (controller, DOF), sorted by controller then DOF.

    Raises:
        SweepConfigError: ``tolerance`` [rad] not finite and > 0.
    """
    from modarm.errors import SweepConfigError

    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise SweepConfigError(f"tolerance must be finite and > 0, got {tolerance}")
    groups: dict[tuple[str, int], list[RunRow]] = {}
    for r in rows:
        groups.setdefault((controller_name(r.controller), r.dof), []).append(r)
    out = []
    for (ctrl, dof), rs in sorted(groups.items()):
        ok = [r for r in rs if r.status is RunStatus.DONE and not r.diverged]
        errs = np.array([r.max_error for r in ok], dtype=float)
        errs = errs[np.isfinite(errs)]
        out.append(
            DofSummary(
                controller=ctrl,
                dof=dof,
                runs=len(rs),
                failed=sum(r.status is RunStatus.FAILED for r in rs),
                diverged=sum(bool(r.diverged) for r in rs if r.status is RunStatus.DONE),
                converged=int(np.sum(errs <= tolerance)) / len(rs),
                median=float(np.median(errs)) if errs.size else math.nan,
                p95=float(np.percentile(errs, 95)) if errs.size else math.nan,
            )
        )
    return out


def dof_table(summary: Sequence[DofSummary], tolerance: float) -> Table:
    """:func:`dof_summary` as a table (errors in rad, 3 significant digits, ``nan`` where
    no run finished)."""
    head = (
        "controller",
        "DOF",
        "runs",
        "failed",
        "diverged",
        f"converged (max err <= {tolerance:g} rad)",
        "median max err [rad]",
        "p95 max err [rad]",
    )
    rows = tuple(
        (s.controller, str(s.dof), str(s.runs), str(s.failed), str(s.diverged),
         f"{s.converged:.2f}", f"{s.median:.3g}", f"{s.p95:.3g}")
        for s in summary
    )  # fmt: skip
    return Table(head, rows)


def dof_error_histogram(rows: Sequence[RunRow], path: str | Path) -> Path:
    """Histogram (log-spaced bins) of the max tracking error after settling [rad] of the
    finished, non-diverged rows, per controller; writes the PNG and returns its path."""
    from matplotlib.figure import Figure

    from modarm.util.atomic import write_figure

    path = Path(path)
    by_ctrl: dict[str, list[float]] = {}
    for r in rows:
        if r.status is RunStatus.DONE and not r.diverged and r.max_error and r.max_error > 0:
            by_ctrl.setdefault(controller_name(r.controller), []).append(r.max_error)
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    if by_ctrl:
        allv = np.concatenate([np.asarray(v) for v in by_ctrl.values()])
        bins = np.geomspace(allv.min() * 0.9, allv.max() * 1.1, 40)
        for ctrl, vals in sorted(by_ctrl.items()):
            ax.hist(vals, bins=bins, alpha=0.6, label=f"{ctrl} ({len(vals)} runs)")
        ax.set_xscale("log")
        ax.legend()
    ax.set_xlabel("max |q - q_ref| after settling [rad]")
    ax.set_ylabel("runs")
    ax.set_title(f"Tracking error over the sweep ({len(rows)} runs)")
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_figure(path, fig, dpi=120)
