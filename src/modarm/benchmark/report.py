"""The report of a suite: a Markdown table people read, figures, and the cells as data.

:func:`write_report` writes into one folder (every file atomically,
:func:`modarm.util.atomic.write_atomic` / :func:`~modarm.util.atomic.write_figure`):

* ``<suite>.md``: the settings (duration, error window, step options, each controller and
  profile as run), then per task and profile a table of assemblies x controllers holding
  the ranked metric (``rank``, default max |e| after settling [rad]) with the step and the
  integrator of each cell, the best controller of each row in bold; a diverged cell says
  when, a failed one says so; then a summary per controller (cells, diverged, median and
  95th percentile of the metric, rows won) and per controller and profile (median,
  tracked / run) (:func:`modarm.benchmark.report_tables.report_markdown`);
* ``<suite>_heatmap.png``: controllers x assemblies per profile (log10 of the metric,
  diverged and failed cells marked), and ``<suite>_errors.png``: the metric's
  distribution per controller and profile (:mod:`modarm.benchmark.report_figures`);
* ``<suite>.parquet`` and ``<suite>.json``: every cell with every metric (a row per cell,
  :func:`modarm.benchmark.cell_view.cells_frame`).

The tables are built from :class:`~modarm.benchmark.table.Table`
(:func:`~modarm.benchmark.table.markdown_table`), the one Markdown writer of the
benchmark's shorthands too. A whole results store, by controller and DOF
(``modarm sweep --report``), is :mod:`modarm.benchmark.dof_report`.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from modarm.benchmark.cell_view import cells_frame, views
from modarm.benchmark.prepare import PreparedSuite
from modarm.benchmark.report_figures import distributions_figure, heatmap_figure
from modarm.benchmark.report_tables import report_markdown
from modarm.benchmark.store import RunRow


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
        heatmap_figure(prepared, cells, out / f"{name}_heatmap.png"),
        distributions_figure(prepared, cells, out / f"{name}_errors.png"),
    ]
    return [md, pq, js, *figs]
