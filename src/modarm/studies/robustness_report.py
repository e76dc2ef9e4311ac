"""The robustness study's report, from its stored cells (:mod:`modarm.studies.robustness`).

:func:`write_study` writes ``robustness.md`` (the profiles table and one table per sweep,
in the benchmark's Markdown form, :func:`modarm.benchmark.table.markdown_table`),
``robustness.json`` (every cell with every metric the engine measured) and the figures:
``robustness_{period,period_delay,noise}.png`` (max |e| after settling against the swept
value) and ``robustness_torque.png`` (the commanded and applied torque of paper_a's last
joint under ``ideal`` and ``hebi``, from a run of those very cells recorded at every step:
the store keeps metrics, not time series). The profiles part is also written as the
benchmark's own report of its suite (:func:`modarm.benchmark.report.write_report`:
``robustness-profiles.md`` with the best controller per row, its heatmap and error
distributions, Parquet and JSON).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from modarm.benchmark.report import write_report
from modarm.benchmark.table import Table, markdown_table, sig
from modarm.studies.robustness import FAIL_ERROR, PROFILES_PART, SWEEP_PARTS, StudyResult

TORQUE_ASSEMBLY = "paper_a"
"""The assembly of the torque figure."""

TORQUE_PROFILES = ("ideal", "hebi")
"""The profiles of the torque figure."""


def _state(c) -> str | None:
    """``div 1.2 s`` / ``failed`` / ``-`` (not run) / None (a finished run)."""
    if c.status == "missing":
        return "-"
    if c.status != "done":
        return "failed"
    if c.diverged:
        return f"div {c.diverged_at:.2g} s"
    return None


def profile_table(result: StudyResult) -> str:
    """Markdown table of part 1 (profiles)."""
    head = (
        "assembly",
        "controller",
        "profile",
        "max abs e [rad]",
        "RMS e [rad]",
        "over limit [s]",
        "TV u [N.m]",
        "energy [J]",
        "diverged",
        "step [s], integrator",
    )
    rows = []
    for c in result.cells:
        if c.part != PROFILES_PART:
            continue
        m = c.metrics
        state = _state(c)
        div = state if state is not None else "no"
        plan = f"{c.step:.3g} {c.integrator}" if c.step is not None else "-"
        rows.append(
            (
                c.assembly,
                c.controller,
                c.profile,
                sig(m.get("max_abs_e")),
                sig(m.get("rms_e")),
                sig(m.get("over_limit_time"), 2),
                sig(m.get("tv")),
                sig(m.get("energy")),
                div,
                plan,
            )
        )
    return markdown_table(Table(head, tuple(rows), "lll" + "r" * 5 + "ll"))


def sweep_table(result: StudyResult, part: str) -> str:
    """Markdown table of a sweep: max |e| [rad] per value; ``div`` / ``fail`` where it
    failed; blank after the first failure (not run)."""
    from modarm.studies.robustness import sweep_values

    cells = [c for c in result.cells if c.part == part]
    if not cells:
        return ""
    noise = part == "noise"
    values = sweep_values(result.size, part)
    label = "noise std [rad]" if noise else "T_s [s]"
    head = ("assembly", f"controller: max abs e [rad] at {label} =", *(f"{v:g}" for v in values))
    groups: dict = {}
    for c in cells:
        groups.setdefault((c.assembly, c.controller), {})[
            c.q_noise if noise else c.control_period
        ] = c
    rows = []
    for (asm, ctrl), by in groups.items():
        row = []
        for v in values:
            c = by.get(v)
            state = None if c is None else _state(c)
            if c is None:
                row.append("")
            elif state is not None:
                row.append(state)
            elif c.failed:
                row.append(f"fail {sig(c.metrics.get('max_abs_e'), 2)}")
            else:
                row.append(sig(c.metrics.get("max_abs_e"), 2))
        rows.append((asm, ctrl, *row))
    return markdown_table(Table(head, tuple(rows), "ll" + "r" * len(values)))


def study_markdown(result: StudyResult) -> str:
    """The whole study as Markdown (profiles table, then one table per sweep)."""
    text = (
        "# Robustness study\n\n"
        f"Runs of {result.size.duration:g} s; error figures after {result.size.settle:g} s, "
        "measured at every step (modarm.benchmark.metrics); "
        f"failure = divergence or max |e| > {FAIL_ERROR:g} rad. Sweeps stop at the first "
        "failure. Over limit: max over joints of the time the command spent beyond the "
        "joint's effort limit; TV u: max over joints of the command's total variation.\n\n"
        "## Profiles\n\n" + profile_table(result)
    )
    for part, what in SWEEP_PARTS.items():
        table = sweep_table(result, part)
        if table:
            text += f"\n## Sweep: {what}\n\n" + table
    return text


def write_study(result: StudyResult, out_dir: str | Path, *, torque: bool = True) -> list[Path]:
    """Write ``robustness.md`` (tables), ``robustness.json``, the figures (PNG; the
    torque figure only when ``torque``: it runs its cells again, recorded at every step)
    and the benchmark's report of the profiles suite (module docstring).

    Every file is written to a temporary name and renamed into place.
    """
    from modarm.util.atomic import write_atomic
    from modarm.util.jsontext import json_default

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    md, js = out / "robustness.md", out / "robustness.json"
    write_atomic(md, study_markdown(result))
    write_atomic(js, json.dumps(result.to_dict(), indent=1, default=json_default))
    paths = [md, js, *_sweep_figures(result, out)]
    rows = [c.row for c in result.cells if c.part == PROFILES_PART and c.row is not None]
    paths += write_report(result.suites[0], rows, out)
    if torque:
        paths += _torque_figure(result, out)
    return paths


def _sweep_figures(result: StudyResult, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from modarm.util.atomic import write_figure

    paths = []
    for part, xlabel in (
        ("period", "control period T_s [s], hold only"),
        ("period_delay", "control period T_s [s], hold + one-period delay"),
        ("noise", "noise std on q [rad] (10 kHz, differenced qd)"),
    ):
        cells = [c for c in result.cells if c.part == part]
        if not cells:
            continue

        def x_of(c, part=part):
            return c.q_noise if part == "noise" else c.control_period

        fig, ax = plt.subplots(figsize=(6, 4))
        for asm, ctrl in dict.fromkeys((c.assembly, c.controller) for c in cells):
            sel = [c for c in cells if c.assembly == asm and c.controller == ctrl]
            y = [
                (c.metrics.get("max_abs_e") or math.nan) if not c.diverged else math.nan
                for c in sel
            ]
            (line,) = ax.plot([x_of(c) for c in sel], y, "o-", label=f"{asm} {ctrl}")
            for c in sel:
                if c.failed:
                    ax.axvline(x_of(c), color=line.get_color(), ls=":", lw=1)
        ax.axhline(FAIL_ERROR, color="k", lw=0.8, ls="--")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("max |e| after settling [rad] (dotted: fails)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        p = out / f"robustness_{part}.png"
        write_figure(p, fig)
        plt.close(fig)
        paths.append(p)
    return paths


def torque_runs(result: StudyResult) -> list[tuple[str, str, object]]:
    """(controller, profile, result) of the torque figure's cells (:data:`TORQUE_ASSEMBLY`
    under :data:`TORQUE_PROFILES`), each run again in this process with its options,
    recorded at every step (:func:`~modarm.sim.composition.compose_run`)."""
    import dataclasses

    from modarm.sim.composition import compose_run

    main = result.suites[0]
    by_name = main.assemblies.by_name()
    if TORQUE_ASSEMBLY not in by_name:
        return []
    a = by_name[TORQUE_ASSEMBLY]
    runs = []
    for c in result.cells:
        if c.part != PROFILES_PART or c.assembly != TORQUE_ASSEMBLY:
            continue
        if c.profile not in TORQUE_PROFILES:
            continue
        opts = dataclasses.replace(c.cell.options, record_rate=None)
        res, _ = compose_run(a.robot, opts, source=a.source.stem).run()
        if res is not None:
            runs.append((c.controller, c.profile, res))
    return runs


def _torque_figure(result: StudyResult, out: Path) -> list[Path]:
    runs = torque_runs(result)
    if not runs:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from modarm.util.atomic import write_figure

    fig, axes = plt.subplots(len(runs), 1, figsize=(7, 1.8 * len(runs)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (ctrl, prof, res) in zip(axes, sorted(runs, key=lambda r: r[:2]), strict=True):
        ax.plot(res.t, res.tau_cmd[:, -1], lw=0.6, label="tau_cmd (last joint)")
        ax.plot(res.t, res.tau[:, -1], lw=0.6, label="tau applied")
        ax.set_title(f"{TORQUE_ASSEMBLY} {ctrl} {prof}", fontsize=8)
        ax.set_ylabel("[N.m]")
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    p = out / "robustness_torque.png"
    write_figure(p, fig)
    plt.close(fig)
    return [p]
