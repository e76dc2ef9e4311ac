"""The suite report's Markdown (:func:`report_markdown`): the settings, per task and profile
the assemblies x controllers table of the ranked metric (the best of each row in bold), and
the summaries per controller and per controller and profile; every table a
:class:`~modarm.benchmark.table.Table`."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from modarm.benchmark.cell_view import CellView, views
from modarm.benchmark.metrics import SCALARS
from modarm.benchmark.prepare import PreparedSuite
from modarm.benchmark.store import RunRow, RunStatus
from modarm.benchmark.table import Table, markdown_table, sig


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
