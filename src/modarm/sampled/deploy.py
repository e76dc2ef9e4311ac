"""The deployment table: the paper's law and ``fuzzy_sampled`` on real drives.

For each assembly x profile (``module``, ``hebi``, ``industrial``, each at T_s = 1 ms with
the one-period computation delay) the paper's parameters (``fuzzy``), the design
(``fuzzy_sampled``, designed for that same drive), computed torque on a +20 % mass model
(the robustness study's ``ct_fair_mass+20%``), and the design's own continuous-time ideal
run (the profile ``ideal``, same numbers): max |e| after settling and the fraction of
samples at the torque limit, from the robustness study's own runs and metrics
(:func:`modarm.studies.robustness.run_options`, :func:`~modarm.studies.robustness.run_metrics`),
so both tables measure alike.

Run: ``python -m modarm.sampled.deploy [--duration 10] [--settle 5] [--assemblies ...]
[--profiles ...] [--hebi-rotor J_m ...]`` prints the markdown table.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass

from modarm.actuation.profile import ActuatorProfile, get_profile

PERIOD = 1e-3
"""The drive's control period of the table [s] (typical drives: 1 kHz)."""

PROFILES = ("module", "hebi", "industrial")
CONTROLLERS = ("fuzzy", "fuzzy_sampled", "ct_fair_mass+20%", "fuzzy_sampled@ideal")
HEBI_ROTOR = 3e-7
"""J_m [kg.m^2] of the HEBI kit 'with rotor inertia' row: the geometric middle of the
ASSUMED range of :data:`modarm.sampled.drives.HEBI_MOTOR_INERTIA` (3e-8 .. 3e-6)."""


def drive_profile(name: str) -> ActuatorProfile:
    """Profile ``name`` at :data:`PERIOD` with the one-period delay."""
    return get_profile(name).replace(control_period=PERIOD, computation_delay=True)


@dataclass(frozen=True)
class Row:
    """One cell: what ran, whether it diverged (and when), its figures."""

    assembly: str
    profile: str
    controller: str
    diverged_at: float | None
    max_e: float | None
    saturated: float | None


def _cases(names, hebi_rotors):
    from modarm.sampled.drives import with_hebi_rotors
    from modarm.studies.robustness import _case

    for name in names:
        case = _case(name)
        yield name, case
        for jm in hebi_rotors if name.startswith("hebi") else ():
            import dataclasses

            robot = with_hebi_rotors(case.robot, jm)
            yield f"{name} +rotor J_m {jm:g}", dataclasses.replace(case, robot=robot)


def run_row(label: str, case, profile_name: str, controller: str, duration: float, settle: float):
    """One cell of the table (module docstring)."""
    import dataclasses

    from modarm.sampled.controller import SampledFuzzyController
    from modarm.sim.composition import compose_run
    from modarm.studies.robustness import StudyController, run_metrics, run_options

    drive = drive_profile(profile_name)
    if controller.startswith("fuzzy_sampled"):
        ctrl = SampledFuzzyController(case.reference, case.robot.plant, drive)
        profile = get_profile("ideal") if controller == "fuzzy_sampled@ideal" else drive
        options = run_options(StudyController.FUZZY, profile, duration)
        options = dataclasses.replace(options, controller="fuzzy_sampled")
    else:
        ctrl = None
        options = run_options(StudyController(controller), drive, duration)
    res, err = compose_run(case.robot, options, case=case, controller=ctrl).run()
    div = None
    if err is not None:
        div = float(res.t[-1]) if res is not None and res.t.size else 0.0
    m = run_metrics(case, res, settle)
    return Row(label, profile_name, controller, div, m.get("max_abs_e"), m.get("saturated"))


def _fmt(row: Row | None) -> str:
    if row is None:
        return "-"
    if row.diverged_at is not None:
        return f"diverged {row.diverged_at:.3g} s"
    e = "-" if row.max_e is None or not math.isfinite(row.max_e) else f"{row.max_e:.3g}"
    s = "-" if row.saturated is None else f"{100.0 * row.saturated:.0f} %"
    return f"{e} ({s})"


def table(rows: list[Row]) -> str:
    """Markdown: one line per assembly x profile, one column per controller:
    max |e| after settling [rad] (fraction of samples at the torque limit)."""
    cols = [c for c in CONTROLLERS if any(r.controller == c for r in rows)]
    head = "| assembly | profile (1 kHz, delay) | " + " | ".join(cols) + " |"
    lines = [head, "|" + " --- |" * (2 + len(cols))]
    keys = list(dict.fromkeys((r.assembly, r.profile) for r in rows))
    by = {(r.assembly, r.profile, r.controller): r for r in rows}
    for a, p in keys:
        cells = [_fmt(by.get((a, p, c))) for c in cols]
        lines.append(f"| {a} | {p} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from modarm.studies.robustness import default_assemblies

    ap = argparse.ArgumentParser(prog="python -m modarm.sampled.deploy", description=__doc__)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--settle", type=float, default=5.0)
    ap.add_argument("--assemblies", nargs="+", default=list(default_assemblies()))
    ap.add_argument("--profiles", nargs="+", default=list(PROFILES))
    ap.add_argument("--controllers", nargs="+", default=list(CONTROLLERS))
    ap.add_argument(
        "--hebi-rotor",
        type=float,
        nargs="*",
        default=[HEBI_ROTOR],
        help="J_m [kg.m^2] of extra HEBI-kit rows with rotor inertia (N^2 J_m)",
    )
    args = ap.parse_args(argv)
    rows: list[Row] = []
    for label, case in _cases(args.assemblies, args.hebi_rotor):
        for p in args.profiles:
            for c in args.controllers:
                row = run_row(label, case, p, c, args.duration, args.settle)
                print(f"{label} {p} {c}: {_fmt(row)}", file=sys.stderr, flush=True)
                rows.append(row)
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
