"""The paper's guarantees re-evaluated on the sampled runs: eq. (44) term by term on
[t0, T] and the residual set of eq. (43), for the paper's parameters and the design, and
for the design run in continuous time (the reference that separates the sampling's effect).

A run is a cell of the deployment suite (its options, :mod:`modarm.sampled.deploy`),
composed as the suite composes it but recorded at every integrator step (the integrals of
eq. 44 need it; the controller state every :data:`STATE_RECORD_RATIO` steps), then checked
by :func:`modarm.hinf.hinf_check` with the plant's AVERAGE split: theta* by the minimax
LP on the visited samples, w of eq. (19)-(21) with the torque the drive applied, V of
eq. (31) with each joint's P_i and eta_i (:func:`modarm.hinf.constants.law_constants`) and
the right-hand side int sum_i rho_i^2 w_i^2 dt. Nothing in eq. (31)-(44) models the hold,
the delay, the saturation, the boundary layer or the floor: the check says whether the
inequality the paper proves for its continuous-time law is still observed on the sampled
loop, term by term.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

WINDOW_START = 5.0
"""t0 [s] of the reported window [t0, T] (the deployment table's settling time)."""

STATE_RECORD_RATIO = 10
"""Record samples (integrator steps) per controller-state sample."""

CONTROLLERS = ("fuzzy", "design")
"""The suite controllers the guarantees apply to on each drive (the fuzzy laws)."""

CONTINUOUS = "design_ideal"
"""The row name of the design for a drive run in continuous time (the suite's
``design_ideal[DRIVE]`` cell under the ``ideal`` profile): the same law and numbers without
the hold, the delay and the drive's sensor and lag, so its row separates what the sampling
does to eq. (44) from what the design's own elements do."""


@dataclass(frozen=True)
class GuaranteeRow:
    """Eq. (44) on [t0, T] and eq. (43) for one run.

    Attributes:
        assembly, drive: the cell's names (for :data:`CONTINUOUS`, the drive designed for).
        controller: a name of :data:`CONTROLLERS`, or :data:`CONTINUOUS`.
        diverged_at: when the run left its bounds [s] (then ``terms`` is None).
        terms: :class:`~modarm.hinf.inequality.WindowTerms` of the AVERAGE split.
        rho: the attenuation levels rho_i, (n,).
    """

    assembly: str
    drive: str
    controller: str
    diverged_at: float | None
    terms: object = None
    rho: tuple[float, ...] = ()


def check_options(robot, options, *, source=None, window_start: float = WINDOW_START):
    """``(result, controller, HinfReport or None, divergence message or None)`` of one run:
    ``options`` composed by :func:`~modarm.sim.composition.compose_run`, recorded at every
    step, checked on [0, T] and [window_start, T]."""
    from modarm.decomposition import Decomposition, LocalSplit
    from modarm.hinf import hinf_check
    from modarm.sim.composition import compose_run

    composed = compose_run(robot, options, source=source)
    cfg = dataclasses.replace(
        composed.config, record_every=1, state_record_every=STATE_RECORD_RATIO
    )
    composed = dataclasses.replace(composed, config=cfg)
    res, err = composed.run()
    if err is not None:
        return res, composed.controller, None, err
    dec = Decomposition.from_plant(robot.plant, LocalSplit.AVERAGE)
    rep = hinf_check(res, composed.controller, [dec], window_starts=(0.0, window_start))
    return res, composed.controller, rep, None


def guarantee_cells(prepared, drives) -> list[tuple[object, str, str]]:
    """``(cell, drive, row name)`` of the prepared suite's cells the guarantees apply to, in
    the order assembly, drive (``drives``' order), :data:`CONTROLLERS` then
    :data:`CONTINUOUS`: the drive's ``fuzzy`` and ``design`` cells, and the design for that
    drive run in continuous time (``design_ideal[DRIVE]`` under ``ideal``) where the suite
    has it."""
    from modarm.sampled.deploy import IDEAL

    names = (*CONTROLLERS, CONTINUOUS)
    picked = []
    for cell in prepared.cells:
        if cell.profile in drives and cell.controller in CONTROLLERS:
            picked.append((cell, cell.profile, cell.controller))
        elif cell.profile == IDEAL:
            for d in drives:
                if cell.controller == f"{CONTINUOUS}[{d}]":
                    picked.append((cell, d, CONTINUOUS))
    order = {a: k for k, a in enumerate(dict.fromkeys(c.assembly for c, _, _ in picked))}
    picked.sort(key=lambda x: (order[x[0].assembly], drives.index(x[1]), names.index(x[2])))
    return picked


def guarantee_rows(prepared, drives, *, announce=None, window_start: float = WINDOW_START):
    """One :class:`GuaranteeRow` per cell of :func:`guarantee_cells` (assembly x drive x
    :data:`CONTROLLERS` and :data:`CONTINUOUS`), each run from its cell's options."""
    from modarm.decomposition import LocalSplit
    from modarm.hinf.constants import law_constants

    by_name = prepared.assemblies.by_name()
    drives = tuple(drives)
    out = []
    for cell, drive, name in guarantee_cells(prepared, drives):
        a = by_name[cell.assembly]
        res, ctrl, rep, err = check_options(
            a.robot, cell.options, source=a.source.stem, window_start=window_start
        )
        rho = tuple(float(r) for r in law_constants(ctrl).rho)
        if rep is None:
            t = float(res.t[-1]) if res is not None and res.t.size else 0.0
            row = GuaranteeRow(cell.assembly, drive, name, t, None, rho)
        else:
            terms = rep.split(LocalSplit.AVERAGE).window(window_start)
            row = GuaranteeRow(cell.assembly, drive, name, None, terms, rho)
        out.append(row)
        if announce is not None:
            announce(f"{cell.label}: " + guarantee_text(row))
    return out


def guarantee_text(row: GuaranteeRow) -> str:
    if row.terms is None:
        return f"diverged {row.diverged_at:.3g} s"
    w = row.terms
    return f"(44) {'holds' if w.holds else 'fails'}, margin {w.margin:.3g}"


def two_dv_parts(terms) -> tuple[float, ...]:
    """2 (V_k(T) - V_k(t0)) for each part k of V (eq. 31), in the order of
    :data:`modarm.hinf.inequality.V_PARTS` (e^T P e / 2, then theta_f, theta_g, theta_p's
    |theta~|^2 / (2 eta)); their sum is 2V(T) - 2V(t0)."""
    from modarm.hinf.inequality import V_PARTS

    return tuple(2.0 * (terms.v_end[k] - terms.v_t0[k]) for k in V_PARTS)


def guarantee_markdown(rows: list[GuaranteeRow]) -> str:
    """The companion table: eq. (44) on [t0, T] term by term (2V at both ends and the change
    of each part of V, :func:`two_dv_parts`), its margin (RHS - LHS, and the smallest over
    the window's state-record times), eq. (43)'s residual set."""
    head = (
        "| assembly | drive | controller | rho_i | 2V(t0) | 2V(T) | 2dV: e, f, g, p | "
        "int e'Qe | int sum rho_i^2 w_i^2 | margin (min) | (44) | in (43) |"
    )
    lines = [head, "|" + " --- |" * 12]
    for r in rows:
        rho = ", ".join(f"{v:.3g}" for v in dict.fromkeys(r.rho))
        if r.terms is None:
            lines.append(
                f"| {r.assembly} | {r.drive} | {r.controller} | {rho} | "
                f"diverged {r.diverged_at:.3g} s | | | | | | | |"
            )
            continue
        w = r.terms
        lines.append(
            f"| {r.assembly} | {r.drive} | {r.controller} | {rho} | {w.two_v_t0:.3g} | "
            f"{w.two_v_end:.3g} | {', '.join(f'{d:.3g}' for d in two_dv_parts(w))} | "
            f"{w.int_eqe:.3g} | {w.rho2_int_w2:.3g} | "
            f"{w.margin:.3g} ({w.min_margin:.3g}) | {'holds' if w.holds else '**fails**'} | "
            f"{100.0 * w.inside_residual_set:.0f} % |"
        )
    return "\n".join(lines)
