"""The suite report's figures: :func:`heatmap_figure` (controllers x assemblies per task and
profile) and :func:`distributions_figure` (the ranked metric's distribution per controller
and profile)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from modarm.benchmark.cell_view import CellView
from modarm.benchmark.metrics import SCALARS
from modarm.benchmark.prepare import PreparedSuite


def heatmap_figure(prepared: PreparedSuite, cells: list[CellView], path: Path) -> Path:
    """Controllers x assemblies per (task, profile): log10 of the ranked metric, diverged
    and failed cells marked x; writes the PNG and returns its path."""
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


def distributions_figure(prepared: PreparedSuite, cells: list[CellView], path: Path) -> Path:
    """Per profile, a box plot per controller of the ranked metric over its tracked cells
    (log scale); writes the PNG and returns its path."""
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
