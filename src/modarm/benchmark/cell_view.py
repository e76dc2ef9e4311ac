"""The cells of a suite with their stored rows: :class:`CellView` (a cell, its row and the
ranked metric), :func:`views` (every cell in suite order) and :func:`cells_frame` (the cells
as data, a row per cell, for the report's Parquet file)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from modarm.benchmark.cells import Cell
from modarm.benchmark.metrics import SCALARS
from modarm.benchmark.prepare import PreparedSuite
from modarm.benchmark.store import RunRow, RunStatus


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
