"""Summary of a sweep: a table by DOF and controller, and a histogram of tracking errors.

For each (controller, DOF) group of the store's rows:

- ``runs``: rows in the group (done + failed);
- ``failed``: runs that raised;
- ``converged``: fraction of all runs that finished, did not diverge and whose
  max error after the settling time is at most ``tolerance`` [rad];
- ``median``, ``p95``: median and 95th percentile (numpy's linear
  interpolation) of the max error after settling, over the finished,
  non-diverged runs [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modarm.errors import SweepConfigError
from modarm.sweep.runs import public_name
from modarm.sweep.store import RunRow, RunStatus

DEFAULT_TOLERANCE = 0.05  # [rad] max error after settling that counts as "converged"


@dataclass(frozen=True)
class SummaryRow:
    """One line of the summary table (errors in [rad], NaN when no run finished)."""

    controller: str
    dof: int
    runs: int
    failed: int
    diverged: int
    converged: float
    median: float
    p95: float


def summary_rows(rows: list[RunRow], *, tolerance: float = DEFAULT_TOLERANCE) -> list[SummaryRow]:
    """The summary table of ``rows``, sorted by controller then DOF."""
    if not (tolerance > 0 and math.isfinite(tolerance)):
        raise SweepConfigError(f"tolerance must be finite and > 0, got {tolerance}")
    groups: dict[tuple[str, int], list[RunRow]] = {}
    for r in rows:
        groups.setdefault((public_name(r.controller), r.dof), []).append(r)
    out = []
    for (ctrl, dof), rs in sorted(groups.items()):
        ok = [r for r in rs if r.status is RunStatus.DONE and not r.diverged]
        errs = np.array([r.max_error for r in ok], dtype=float)
        errs = errs[np.isfinite(errs)]
        conv = int(np.sum(errs <= tolerance))
        out.append(
            SummaryRow(
                controller=ctrl,
                dof=dof,
                runs=len(rs),
                failed=sum(r.status is RunStatus.FAILED for r in rs),
                diverged=sum(bool(r.diverged) for r in rs if r.status is RunStatus.DONE),
                converged=conv / len(rs),
                median=float(np.median(errs)) if errs.size else math.nan,
                p95=float(np.percentile(errs, 95)) if errs.size else math.nan,
            )
        )
    return out


def format_table(summary: list[SummaryRow], *, tolerance: float = DEFAULT_TOLERANCE) -> str:
    """A Markdown table of the summary (errors in rad, as everywhere in modarm's tables and
    figures; 3 significant digits)."""
    head = (
        f"| controller | DOF | runs | failed | diverged | converged (max err <= "
        f"{tolerance:g} rad) | median max err [rad] | p95 max err [rad] |"
    )
    lines = [head, "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in summary:
        lines.append(
            f"| {s.controller} | {s.dof} | {s.runs} | {s.failed} | {s.diverged} | "
            f"{s.converged:.2f} | {s.median:.3g} | {s.p95:.3g} |"
        )
    return "\n".join(lines)


def plot_error_histogram(rows: list[RunRow], path: str | Path) -> Path:
    """Histogram (log-spaced bins) of the max tracking error after settling, per controller.

    Writes a PNG (matplotlib ``Figure`` rendered by Agg, no pyplot state) and returns its path.
    """
    from matplotlib.figure import Figure  # no pyplot: rendered by the Agg canvas, headless

    path = Path(path)
    by_ctrl: dict[str, np.ndarray] = {}
    for r in rows:
        if r.status is RunStatus.DONE and not r.diverged and r.max_error and r.max_error > 0:
            by_ctrl.setdefault(public_name(r.controller), []).append(r.max_error)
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
    n_runs = len(rows)
    ax.set_title(f"Tracking error over the sweep ({n_runs} runs)")
    path.parent.mkdir(parents=True, exist_ok=True)
    from modarm.util.atomic import write_figure

    write_figure(path, fig, dpi=120)
    return path
