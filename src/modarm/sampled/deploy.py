"""The deployment table: the paper's law and its sampled-data design on real drives.

The runs are the benchmark suite ``benchmarks/deploy-v1.yaml`` (:data:`SUITE_FILE`): every
shipped assembly and the fixed-base example-robot-data arms under the drives ``module``,
``hebi`` and ``industrial``, each at T_s = 1 ms with the one-period delay, the paper's
parameters (``fuzzy``), the design for the drive it runs on (``design``: ``fuzzy_sampled``),
PD, computed torque exact and on a +20 % mass model (fair gains), and ``design_ideal[DRIVE]``, the
design for DRIVE run on the ``ideal`` profile (its continuous-time reference).
``modarm study deploy`` runs the suite with the benchmark engine (resuming from its store)
and this module turns the store into the table (:func:`deploy_rows`,
:func:`table_markdown`): per assembly x drive, max |e| after settling and the time the
command spent beyond its torque limit, and the three bars of the design:

* it never diverges;
* max |e| <= :data:`IDEAL_FACTOR` x its own continuous-time max |e|;
* max |e| <= :data:`TRACKING_BAR` wherever computed torque on the +20 % model is within it.

:func:`coupling_of` is an assembly's kappa_m = max_k lambda_max(M(y_r(t_k))^-1 diag(m)) over
the cell's reference (the design's one global assumption, kappa_m <= kappa_bar,
docs/sampled_design.md section 3); a row beyond it is marked.

:func:`rotor_rows` is the HEBI kits' reflected-inertia sensitivity: the suite's own cells
(same options, composed by :func:`~modarm.sim.composition.compose_run` as every cell is)
on the kit whose actuators carry N^2 J_m (:func:`modarm.sampled.drives.with_hebi_rotors`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DRIVES = ("module", "hebi", "industrial")
"""The suite's drive profiles (its ``profiles:`` names), in table order."""

COLUMNS = ("fuzzy", "design", "pd", "ct", "ct_mass+20%")
"""The suite's controllers under each drive, in table order."""

IDEAL = "ideal"
"""The suite's continuous-time profile: ``design_ideal[DRIVE]`` runs under it."""

SUITE_FILE = "deploy-v1.yaml"
"""The suite, in the shipped benchmarks folder (:func:`suite_path`)."""

TRACKING_BAR = 0.05
"""[rad] The paper's claimed tracking: the bar wherever computed torque (+20 %) meets it."""

IDEAL_FACTOR = 3.0
"""The design's sampled max |e| at most this times its continuous-time one."""

CT_MODEL_ERROR = "ct_mass+20%"
"""The suite controller that decides where :data:`TRACKING_BAR` applies."""

COUPLING_SAMPLES = 201
"""Reference samples (evenly spaced over [0, duration], both ends) of :func:`coupling_of`."""


def coupling_of(robot, options, source: str | None = None, samples: int = COUPLING_SAMPLES):
    """kappa_m of a cell: max over ``samples`` evenly spaced t_k in [0, duration] of
    lambda_max(M(y_r(t_k))^-1 diag(m)) (:func:`~modarm.sampled.inertia.coupling_number`),
    y_r the cell's reference (:func:`~modarm.sim.composition.reference_case`), m the local
    inertia bounds of the cell's ``bound`` parameter (default ``segment``:
    :func:`~modarm.sampled.inertia.local_inertia`).

    Returns:
        (kappa_m, kappa_bar): kappa_bar the cell's ``coupling`` parameter (default
        :class:`~modarm.sampled.design.SampledDesign`'s).
    """
    import numpy as np

    from modarm.sampled.design import SampledDesign
    from modarm.sampled.inertia import InertiaBound, coupling_number, local_inertia
    from modarm.sim.composition import reference_case

    params = dict(options.controller_params)
    bound = InertiaBound(str(params.get("bound", InertiaBound.SEGMENT.value)))
    bar = float(params.get("coupling", SampledDesign().coupling))
    case, opts, _ = reference_case(robot, options, source=source)
    plant = robot.plant
    m = local_inertia(plant.model, bound)
    ts = np.linspace(0.0, float(opts.duration), samples)
    kappa = max(coupling_number(plant.mass_matrix(case.reference.evaluate(t)[0]), m) for t in ts)
    return float(kappa), bar


def suite_couplings(prepared, controller: str = "design") -> dict[str, tuple[float, float]]:
    """assembly -> (kappa_m, kappa_bar) (:func:`coupling_of`) of its first ``controller``
    cell (the reference and the design's options are those of every drive's cell)."""
    by_name = prepared.assemblies.by_name()
    out: dict[str, tuple[float, float]] = {}
    for cell in prepared.cells:
        if cell.controller != controller or cell.assembly in out:
            continue
        a = by_name[cell.assembly]
        out[cell.assembly] = coupling_of(a.robot, cell.options, a.source.stem)
    return out


def suite_path():
    """The shipped suite file (:data:`SUITE_FILE` in ``benchmarks/``)."""
    from modarm.util.paths import BENCHMARKS_DIR

    return BENCHMARKS_DIR / SUITE_FILE


def load_deploy_suite(path=None, assemblies: tuple[str, ...] | None = None):
    """The suite (default: the shipped one), with only ``assemblies`` (shipped names or
    ``example:NAME``) when given: the same controllers, drives and options."""
    import dataclasses

    from modarm.benchmark.suite import AssemblyEntry, load_suite

    suite = load_suite(path if path is not None else suite_path())
    if assemblies is not None:
        entries = tuple(AssemblyEntry(a, f"assemblies[{i}]") for i, a in enumerate(assemblies))
        suite = dataclasses.replace(suite, assemblies=entries)
    return suite


@dataclass(frozen=True)
class Entry:
    """One cell as the table shows it.

    Attributes:
        status: the store's status (done, failed, missing).
        max_e: max |e| over the error window and the joints [rad] (None: none).
        over_limit: max over joints of the time |u| exceeded its effort limit [s].
        diverged_at: when the run left its bounds [s] (None: it did not).
        error: a failed cell's error text.
    """

    status: str
    max_e: float | None = None
    over_limit: float | None = None
    diverged_at: float | None = None
    error: str | None = None

    @property
    def diverged(self) -> bool:
        return self.diverged_at is not None

    @property
    def tracked(self) -> bool:
        """Done, not diverged, with a finite error."""
        return (
            self.status == "done"
            and not self.diverged
            and self.max_e is not None
            and math.isfinite(self.max_e)
        )

    def text(self) -> str:
        """``0.0123 (0.4 s)``: max |e| [rad] (time beyond the torque limit); ``diverged 1.2
        s``; ``failed``; ``-`` (not run)."""
        if self.status == "missing":
            return "-"
        if self.status != "done":
            return self.status
        if self.diverged:
            return f"diverged {self.diverged_at:.3g} s"
        e = "-" if self.max_e is None or not math.isfinite(self.max_e) else f"{self.max_e:.3g}"
        s = "-" if self.over_limit is None else f"{self.over_limit:.2g} s"
        return f"{e} ({s})"


MISSING = Entry("missing")


def entry_of_metrics(m: dict) -> Entry:
    """The :class:`Entry` of a run's metrics (:func:`~modarm.benchmark.metrics.cell_metrics`)."""
    return Entry(
        "done",
        m.get("max_abs_e"),
        m.get("over_limit_time"),
        m.get("diverged_at") if m.get("diverged") else None,
    )


def run_options(robot, options, source: str | None = None) -> Entry:
    """A cell's run on ``robot``: its options composed by
    :func:`~modarm.sim.composition.compose_run` and measured by
    :func:`~modarm.benchmark.metrics.cell_metrics`, as the benchmark's workers do."""
    from modarm.benchmark.metrics import cell_metrics
    from modarm.sim.composition import compose_run

    res, err = compose_run(robot, options, source=source).run()
    return entry_of_metrics(cell_metrics(res, err))


def entry_of(row) -> Entry:
    """The :class:`Entry` of a store row (:class:`~modarm.benchmark.store.RunRow`)."""
    m = row.metrics or {}
    return Entry(
        row.status.value,
        m.get("max_abs_e"),
        m.get("over_limit_time"),
        m.get("diverged_at") if m.get("diverged") else None,
        row.error,
    )


def suite_entries(prepared, rows) -> dict[tuple[str, str, str], Entry]:
    """(assembly, profile, controller) -> :class:`Entry` for every cell of the prepared
    suite (``MISSING`` where the store has no row)."""
    by_key = {r.key: r for r in rows}
    return {
        (c.assembly, c.profile, c.controller): (
            entry_of(by_key[c.key]) if c.key in by_key else MISSING
        )
        for c in prepared.cells
    }


@dataclass(frozen=True)
class DeployRow:
    """One assembly under one drive: every controller and the design's bars.

    Attributes:
        assembly, drive: the names. cells: controller -> :class:`Entry` (:data:`COLUMNS`).
        ideal: the design's continuous-time run (``design_ideal[DRIVE]`` under ``ideal``).
        coupling: (kappa_m, kappa_bar) of the assembly (:func:`coupling_of`; None: not
            computed).
    """

    assembly: str
    drive: str
    cells: dict
    ideal: Entry
    coupling: tuple[float, float] | None = None

    @property
    def beyond_allowance(self) -> bool | None:
        """kappa_m > kappa_bar: the design's assumption does not hold (None: unknown)."""
        if self.coupling is None:
            return None
        return self.coupling[0] > self.coupling[1]

    @property
    def design(self) -> Entry:
        return self.cells.get("design", MISSING)

    @property
    def holds(self) -> bool | None:
        """The design never diverges (None: not run)."""
        d = self.design
        return None if d.status == "missing" else d.tracked

    @property
    def within_ideal(self) -> bool | None:
        """max |e| <= IDEAL_FACTOR x the continuous-time one (None: either missing)."""
        d, i = self.design, self.ideal
        if d.status == "missing" or not i.tracked:
            return None
        return d.tracked and d.max_e <= IDEAL_FACTOR * i.max_e

    @property
    def bar_applies(self) -> bool:
        """Computed torque on the +20 % model tracks within TRACKING_BAR."""
        ct = self.cells.get(CT_MODEL_ERROR, MISSING)
        return ct.tracked and ct.max_e <= TRACKING_BAR

    @property
    def meets_bar(self) -> bool | None:
        """Within TRACKING_BAR where it applies (None where it does not)."""
        if not self.bar_applies:
            return None
        return self.design.tracked and self.design.max_e <= TRACKING_BAR


def deploy_rows(entries: dict, couplings: dict | None = None) -> list[DeployRow]:
    """One :class:`DeployRow` per assembly x drive present in ``entries``, in suite order,
    with the assembly's (kappa_m, kappa_bar) from ``couplings`` (:func:`suite_couplings`)."""
    order = list(dict.fromkeys(a for a, _, _ in entries))
    couplings = couplings or {}
    out = []
    for a in order:
        for d in DRIVES:
            cells = {c: entries[(a, d, c)] for c in COLUMNS if (a, d, c) in entries}
            if cells:
                ideal = entries.get((a, IDEAL, f"design_ideal[{d}]"), MISSING)
                out.append(DeployRow(a, d, cells, ideal, couplings.get(a)))
    return out


def _mark(v: bool | None) -> str:
    return "" if v is None else ("yes" if v else "**no**")


def _coupling_text(row: DeployRow) -> str:
    """``2.71``; ``**9.9** > 5`` beyond the allowance; ``-`` not computed."""
    if row.coupling is None:
        return "-"
    kappa, bar = row.coupling
    return f"**{kappa:.3g}** > {bar:g}" if row.beyond_allowance else f"{kappa:.3g}"


def table_markdown(rows: list[DeployRow]) -> str:
    """The table: one line per assembly x drive; kappa_m (bold where it exceeds kappa_bar);
    cells ``max |e| [rad] (time beyond the torque limit [s])``; the design's bars (yes /
    **no** / blank where not applicable)."""
    head = (
        "| assembly | drive | kappa_m | "
        + " | ".join(COLUMNS)
        + " | design, continuous | holds | <= 3x cont. | <= 0.05 where ct +20 % is |"
    )
    lines = [head, "|" + " --- |" * (len(COLUMNS) + 7)]
    for r in rows:
        cells = [r.cells.get(c, MISSING).text() for c in COLUMNS]
        lines.append(
            f"| {r.assembly} | {r.drive} | {_coupling_text(r)} | "
            + " | ".join(cells)
            + f" | {r.ideal.text()} | {_mark(r.holds)} | {_mark(r.within_ideal)} "
            f"| {_mark(r.meets_bar)} |"
        )
    return "\n".join(lines)


def bars_summary(rows: list[DeployRow]) -> str:
    """How many rows meet each bar, and which do not."""

    def count(attr):
        vals = [(r, getattr(r, attr)) for r in rows]
        known = [(r, v) for r, v in vals if v is not None]
        bad = [f"{r.assembly}/{r.drive}" for r, v in known if not v]
        return sum(1 for _, v in known if v), len(known), bad

    out = []
    for attr, what in (
        ("holds", "never diverges"),
        ("within_ideal", f"within {IDEAL_FACTOR:g}x its continuous-time max |e|"),
        ("meets_bar", f"within {TRACKING_BAR:g} rad where ct +20 % is"),
    ):
        ok, n, bad = count(attr)
        line = f"- {what}: {ok} of {n}"
        if bad:
            line += " (not: " + ", ".join(bad) + ")"
        out.append(line)
    beyond = list(dict.fromkeys(r.assembly for r in rows if r.beyond_allowance))
    if any(r.coupling is not None for r in rows):
        out.append(
            "- kappa_m > kappa_bar (the design's assumption does not hold): "
            + (", ".join(beyond) if beyond else "none")
        )
    return "\n".join(out)


# --- the HEBI kits' reflected rotor inertia ---------------------------------------------------

ROTOR_CONTROLLERS = ("fuzzy", "design")
"""The controllers of the sensitivity table."""


@dataclass(frozen=True)
class RotorRow:
    """One HEBI kit at one J_m [kg.m^2] (None: the kit as shipped) under ``hebi``."""

    assembly: str
    motor_inertia: float | None
    cells: dict


def rotor_rows(prepared, entries: dict, motor_inertias, *, announce=None) -> list[RotorRow]:
    """The suite's ``hebi`` cells of :data:`ROTOR_CONTROLLERS` on every HEBI kit of the suite,
    as shipped (from the store) and with N^2 J_m at each of ``motor_inertias``.

    The runs with rotors are the very cells' options on the modified robot, composed by
    :func:`~modarm.sim.composition.compose_run` and measured by
    :func:`~modarm.benchmark.metrics.cell_metrics` (as every cell of the suite).
    """
    from modarm.sampled.drives import HEBI_GEAR_RATIO, with_hebi_rotors

    by_name = prepared.assemblies.by_name()
    out = []
    kits = [
        a
        for a in by_name
        if any(getattr(i, "module", None) in HEBI_GEAR_RATIO for i in by_name[a].robot.instances)
    ]
    for a in kits:
        shipped = {c: entries.get((a, "hebi", c), MISSING) for c in ROTOR_CONTROLLERS}
        out.append(RotorRow(a, None, shipped))
        for jm in motor_inertias:
            robot = with_hebi_rotors(by_name[a].robot, float(jm))
            cells = {}
            for cell in prepared.cells:
                if cell.assembly != a or cell.profile != "hebi":
                    continue
                if cell.controller not in ROTOR_CONTROLLERS:
                    continue
                cells[cell.controller] = run_options(robot, cell.options, by_name[a].source.stem)
                if announce is not None:
                    announce(f"{a} J_m = {jm:g} {cell.controller}: {cells[cell.controller].text()}")
            out.append(RotorRow(a, float(jm), cells))
    return out


def rotor_markdown(rows: list[RotorRow]) -> str:
    """The sensitivity table: one line per kit x J_m."""
    lines = [
        "| assembly | J_m [kg.m^2] | " + " | ".join(ROTOR_CONTROLLERS) + " |",
        "|" + " --- |" * (2 + len(ROTOR_CONTROLLERS)),
    ]
    for r in rows:
        jm = "none (housing only)" if r.motor_inertia is None else f"{r.motor_inertia:g}"
        cells = [r.cells.get(c, MISSING).text() for c in ROTOR_CONTROLLERS]
        lines.append(f"| {r.assembly} | {jm} | " + " | ".join(cells) + " |")
    return "\n".join(lines)
