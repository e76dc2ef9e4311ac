"""The report of a suite: a Markdown table people read, figures, and the cells as data.

:func:`write_report` writes into one folder (every file atomically,
:func:`modarm.util.atomic.write_atomic` / :func:`~modarm.util.atomic.write_figure`):

* ``<suite>.md``: the settings (duration, error window, step options, each controller and
  profile as run), then per task and profile a table of assemblies x controllers holding
  the ranked metric (``rank``, default max |e| after settling [rad]) with the step and the
  integrator of each cell, the best controller of each row in bold; a diverged cell says
  when, a failed one says so; then a summary per controller (cells, diverged, median and
  95th percentile of the metric, rows won) and per controller and profile (median,
  tracked / run);
* ``<suite>_heatmap.png``: controllers x assemblies per profile (log10 of the metric,
  diverged and failed cells marked), and ``<suite>_errors.png``: the metric's
  distribution per controller and profile;
* ``<suite>.parquet`` and ``<suite>.json``: every cell with every metric (a row per cell).

The tables are built from :class:`Table` (:func:`markdown_table`), the one Markdown writer
of the benchmark's shorthands too. A whole results store, by controller and DOF
(``modarm sweep --report``), is :func:`dof_summary` / :func:`dof_table` with the histogram
:func:`dof_error_histogram`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from modarm.benchmark.cells import Cell
from modarm.benchmark.metrics import SCALARS
from modarm.benchmark.prepare import PreparedSuite
from modarm.benchmark.store import RunRow, RunStatus


@dataclass(frozen=True)
class Table:
    """A Markdown table: a header (each column with its unit) and rows of texts."""

    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: str = ""  # one of "l", "r" per column ("" = left for the first, right after)


def markdown_table(table: Table) -> str:
    """The table as GitHub Markdown."""
    align = table.align or "l" + "r" * (len(table.head) - 1)
    rule = "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"
    lines = ["| " + " | ".join(table.head) + " |", rule]
    lines += ["| " + " | ".join(r) + " |" for r in table.rows]
    return "\n".join(lines) + "\n"


def sig(x: float | None, digits: int = 3) -> str:
    """``x`` to ``digits`` significant digits ("-" for None, "0" for 0)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


@dataclass(frozen=True)
class CellView:
    """A cell and its stored row (None: not run yet)."""

    cell: Cell
    row: RunRow | None
    rank: str = "max_abs_e"

    @property
    def value(self) -> float | None:
        return None if self.metrics is None else self.metrics.get(self.rank)

    @property
    def metrics(self) -> dict | None:
        return None if self.row is None else self.row.metrics

    @property
    def ok(self) -> bool:
        """Finished, not diverged, with a finite metric."""
        m = self.metrics
        if self.row is None or self.row.status is not RunStatus.DONE or m is None:
            return False
        v = m.get(self.rank)
        return not m.get("diverged") and v is not None and math.isfinite(v)


def views(prepared: PreparedSuite, rows: Sequence[RunRow]) -> list[CellView]:
    """Every cell of the suite with its row, in suite order."""
    by_key = {r.key: r for r in rows}
    return [CellView(c, by_key.get(c.key), prepared.suite.rank) for c in prepared.cells]


def cell_text(v: CellView, best: bool) -> str:
    """One table cell: the metric (bold when best), then the step and integrator."""
    if v.row is None:
        return "not run"
    if v.row.status is RunStatus.FAILED:
        return "failed"
    m = v.metrics or {}
    how = f"<sub>{sig(m.get('step'), 2)} {m.get('integrator', '')}</sub>"
    if m.get("diverged"):
        at = m.get("diverged_at")
        return f"div. {sig(at, 3)} s {how}" if at is not None else f"diverged {how}"
    text = sig(v.value)
    return f"**{text}** {how}" if best else f"{text} {how}"


def grid_tables(prepared: PreparedSuite, cells: list[CellView]) -> list[tuple[str, Table]]:
    """Per (task, profile): the assemblies x controllers table of the ranked metric."""
    scalar = SCALARS[prepared.suite.rank]
    controllers = [c.name for c in prepared.controllers]
    out = []
    for task in prepared.tasks:
        for prof in prepared.profiles:
            sel = [v for v in cells if v.cell.task == task.name and v.cell.profile == prof.name]
            if not sel:
                continue
            rows = []
            for asm in dict.fromkeys(v.cell.assembly for v in sel):
                line = {v.cell.controller: v for v in sel if v.cell.assembly == asm}
                ok = [v.value for v in line.values() if v.ok]
                top = min(ok) if ok and scalar.lower_is_better else (max(ok) if ok else None)
                texts = [
                    cell_text(line[c], line[c].ok and line[c].value == top) if c in line else ""
                    for c in controllers
                ]
                dof = prepared.assembly(asm).dof
                rows.append((f"{asm} ({dof})", *texts))
            title = f"task `{task.name}`, profile `{prof.name}`"
            head = ("assembly (DOF)", *controllers)
            out.append((title, Table(head, tuple(rows))))
    return out


def controller_summary(prepared: PreparedSuite, cells: list[CellView]) -> Table:
    """Per controller: cells, finished, diverged, failed, median and p95 of the ranked
    metric over the finished cells, and the rows it won."""
    scalar = SCALARS[prepared.suite.rank]
    wins: dict[str, int] = {}
    groups: dict[tuple, list[CellView]] = {}
    for v in cells:
        groups.setdefault((v.cell.assembly, v.cell.task, v.cell.profile), []).append(v)
    for line in groups.values():
        ok = [v for v in line if v.ok]
        if ok:
            best = min(ok, key=lambda v: v.value)
            wins[best.cell.controller] = wins.get(best.cell.controller, 0) + 1
    rows = []
    for c in prepared.controllers:
        mine = [v for v in cells if v.cell.controller == c.name]
        ok = np.array([v.value for v in mine if v.ok], dtype=float)
        div = sum(1 for v in mine if v.metrics and v.metrics.get("diverged"))
        fail = sum(1 for v in mine if v.row is not None and v.row.status is RunStatus.FAILED)
        rows.append(
            (
                c.name,
                str(len(mine)),
                str(ok.size),
                str(div),
                str(fail),
                sig(float(np.median(ok))) if ok.size else "-",
                sig(float(np.percentile(ok, 95))) if ok.size else "-",
                str(wins.get(c.name, 0)),
            )
        )
    unit = f"[{scalar.unit}]"
    head = (
        "controller",
        "cells",
        "tracked",
        "diverged",
        "failed",
        f"median {scalar.name} {unit}",
        f"p95 {scalar.name} {unit}",
        "rows won",
    )
    return Table(head, tuple(rows))


def profile_summary(prepared: PreparedSuite, cells: list[CellView]) -> Table:
    """Per controller and profile (all assemblies and tasks): the median of the ranked
    metric over the tracked cells, and tracked / run cells (diverged and failed ones are
    not tracked; cells not run yet are left out of both counts)."""
    scalar = SCALARS[prepared.suite.rank]
    rows = []
    for c in prepared.controllers:
        texts = []
        for p in prepared.profiles:
            mine = [v for v in cells if v.cell.controller == c.name and v.cell.profile == p.name]
            ran = [v for v in mine if v.row is not None]
            ok = np.array([v.value for v in ran if v.ok], dtype=float)
            med = sig(float(np.median(ok))) if ok.size else "-"
            texts.append(f"{med} ({ok.size}/{len(ran)})")
        rows.append((c.name, *texts))
    head = ("controller", *(f"{p.name}: median {scalar.name} [{scalar.unit}] (tracked/run)"
                            for p in prepared.profiles))  # fmt: skip
    return Table(head, tuple(rows))


def settings_text(prepared: PreparedSuite) -> str:
    """What every cell shares, and how each controller and profile was run."""
    s = prepared.suite
    scalar = SCALARS[s.rank]
    if s.settle is None:
        from modarm.results.result import error_window

        lo, hi = error_window(s.duration)
        window = f"[{lo:g}, {hi:g}] s (the settling rule: t >= min(5 s, T/4))"
    else:
        window = f"t >= {s.settle:g} s (the suite's own settling time)"
    step = (
        "auto (the step planner's, per cell)" if s.options.step is None else f"{s.options.step:g} s"
    )
    lines = [
        f"{len(prepared.cells)} cells: {len(prepared.assemblies.assemblies)} assemblies x "
        f"{len(prepared.tasks)} task(s) x {len(prepared.profiles)} profile(s) x "
        f"{len(prepared.controllers)} controller(s); runs of {s.duration:g} s, errors over "
        f"{window}; step {step}, integrator {s.options.integrator}, seed {s.options.seed}.",
        f"Each cell: {scalar.text} [{scalar.unit}]; the best of each row in bold; under "
        "each value the cell's step [s] and integrator.",
        "",
        "Controllers:",
    ]
    for c in prepared.controllers:
        opts = ", ".join(
            f"{k} = {v.value if hasattr(v, 'value') else v}"
            for k, v in c.options
            if k != "controller"
        )
        kind = dict(c.options)["controller"]
        lines.append(
            f"- `{c.name}`: {kind.value if hasattr(kind, 'value') else kind}"
            + (f" ({opts})" if opts else "")
        )
    lines += ["", "Profiles:"]
    for p in prepared.profiles:
        over = ", ".join(f"{k} = {v}" for k, v in p.entry.overrides)
        lines.append(f"- `{p.name}`: {p.profile.name.value}" + (f" with {over}" if over else ""))
    return "\n".join(lines) + "\n"


def report_markdown(prepared: PreparedSuite, rows: Sequence[RunRow]) -> str:
    """The whole report as Markdown (see the module docstring)."""
    s = prepared.suite
    cells = views(prepared, rows)
    text = f"# Benchmark `{s.name}`\n\n"
    if s.description:
        text += s.description + "\n\n"
    text += settings_text(prepared) + "\n"
    for title, table in grid_tables(prepared, cells):
        text += f"## {title}\n\n" + markdown_table(table) + "\n"
    text += "## Controllers over all cells\n\n" + markdown_table(
        controller_summary(prepared, cells)
    )
    text += "\n## Controllers per profile\n\n" + markdown_table(profile_summary(prepared, cells))
    return text


def cells_frame(prepared: PreparedSuite, rows: Sequence[RunRow]):
    """One row per cell: its coordinates, key, status and every scalar metric (NaN when
    absent), step and integrator (a ``pandas.DataFrame``)."""
    import pandas as pd

    records = []
    for v in views(prepared, rows):
        m = v.metrics or {}
        rec = {
            "suite": prepared.suite.name,
            "assembly": v.cell.assembly,
            "dof": prepared.assembly(v.cell.assembly).dof,
            "task": v.cell.task,
            "profile": v.cell.profile,
            "controller": v.cell.controller,
            "key": v.cell.key,
            "status": "not run" if v.row is None else v.row.status.value,
            "diverged": bool(m.get("diverged", False)),
            "step": m.get("step", math.nan),
            "integrator": m.get("integrator", ""),
        }
        for name in SCALARS:
            val = m.get(name)
            rec[name] = math.nan if val is None else float(val)
        rec["wall_s"] = math.nan if v.row is None else v.row.wall_time
        records.append(rec)
    return pd.DataFrame.from_records(records)


def _heatmap(prepared: PreparedSuite, cells: list[CellView], path: Path) -> Path:
    from matplotlib.figure import Figure

    from modarm.util.atomic import write_figure

    scalar = SCALARS[prepared.suite.rank]
    panels = [(t.name, p.name) for t in prepared.tasks for p in prepared.profiles]
    ctrls = [c.name for c in prepared.controllers]
    fig = Figure(
        figsize=(
            2.2 + 1.1 * len(ctrls) * len(panels),
            1.2 + 0.32 * len(prepared.assemblies.assemblies),
        ),
        layout="constrained",
    )
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    vals = [v.value for v in cells if v.ok and v.value > 0]
    lo, hi = (math.log10(min(vals)), math.log10(max(vals))) if vals else (-3.0, 0.0)
    image = None
    for ax, (task, prof) in zip(axes, panels, strict=True):
        sel = [v for v in cells if v.cell.task == task and v.cell.profile == prof]
        asms = list(dict.fromkeys(v.cell.assembly for v in sel))
        grid = np.full((len(asms), len(ctrls)), np.nan)
        for v in sel:
            i, j = asms.index(v.cell.assembly), ctrls.index(v.cell.controller)
            if v.ok and v.value > 0:
                grid[i, j] = math.log10(v.value)
            elif v.row is not None:
                ax.text(j, i, "x", ha="center", va="center", fontsize=8, color="k")
        image = ax.imshow(grid, vmin=lo, vmax=hi, cmap="viridis_r", aspect="auto")
        ax.set_xticks(range(len(ctrls)), ctrls, rotation=60, ha="right", fontsize=7)
        ax.set_yticks(range(len(asms)), asms, fontsize=7)
        ax.set_title(f"{task} / {prof}", fontsize=8)
    if image is not None:
        fig.colorbar(
            image,
            ax=list(axes),
            label=f"log10 {scalar.name} [{scalar.unit}] (x: diverged or failed)",
        )
    return write_figure(path, fig)


def _distributions(prepared: PreparedSuite, cells: list[CellView], path: Path) -> Path:
    from matplotlib.figure import Figure

    from modarm.util.atomic import write_figure

    scalar = SCALARS[prepared.suite.rank]
    profs = [p.name for p in prepared.profiles]
    ctrls = [c.name for c in prepared.controllers]
    fig = Figure(figsize=(1.2 + 1.6 * len(profs), 3.6), layout="constrained")
    axes = fig.subplots(1, len(profs), squeeze=False, sharey=True)[0]
    for ax, prof in zip(axes, profs, strict=True):
        data = []
        for c in ctrls:
            data.append(
                [
                    v.value
                    for v in cells
                    if v.cell.profile == prof and v.cell.controller == c and v.ok and v.value > 0
                ]
            )
        pos = [i for i, d in enumerate(data) if d]
        if pos:
            ax.boxplot([data[i] for i in pos], positions=pos, widths=0.6, showfliers=True)
        ax.set_yscale("log")
        ax.set_xticks(range(len(ctrls)), ctrls, rotation=60, ha="right", fontsize=7)
        ax.set_title(prof, fontsize=8)
    axes[0].set_ylabel(f"{scalar.name} [{scalar.unit}] (tracked cells)")
    return write_figure(path, fig)


def write_report(
    prepared: PreparedSuite, rows: Sequence[RunRow], out_dir: str | Path
) -> list[Path]:
    """Write the report files (see the module docstring); returns their paths."""
    from modarm.util.atomic import write_atomic
    from modarm.util.jsontext import json_default

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    name = prepared.suite.name
    cells = views(prepared, rows)
    md = write_atomic(out / f"{name}.md", report_markdown(prepared, rows))
    frame = cells_frame(prepared, rows)
    pq = write_atomic(out / f"{name}.parquet", lambda fh: frame.to_parquet(fh, index=False))
    full = [
        {
            **{k: getattr(v.cell, k) for k in ("assembly", "task", "profile", "controller", "key")},
            "status": None if v.row is None else v.row.status.value,
            "metrics": v.metrics,
            "error": None if v.row is None else v.row.error,
        }
        for v in cells
    ]
    js = write_atomic(
        out / f"{name}.json",
        json.dumps({"suite": name, "cells": full}, indent=1, default=json_default),
    )
    figs = [
        _heatmap(prepared, cells, out / f"{name}_heatmap.png"),
        _distributions(prepared, cells, out / f"{name}_errors.png"),
    ]
    return [md, pq, js, *figs]


# --- a whole store by controller and DOF (``modarm sweep --report``) ------------------------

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
