"""Measures a suite adds to its cells' metrics (``measures:``), computed on the worker.

A measure reads what the full-rate metrics (:mod:`modarm.benchmark.metrics`) cannot: the
run's record and its controller. :data:`Measure.L2_GAIN` is the attenuation of eq. (44):
:func:`modarm.hinf.hinf_check` with the plant's AVERAGE split on each window [t0, T] of
:data:`modarm.hinf.WINDOW_STARTS` (within the run), the gain |e|_Q / |w|, both norms,
whether eq. (44) holds and the fraction of the window inside the residual set of eq.
(43). Its integrals are trapezoids on the record, so a suite that names it sets the
record it needs (``options.record_rate``, the integration step).
"""

from __future__ import annotations

import enum


class Measure(enum.Enum):
    """The measures a suite may name."""

    L2_GAIN = "l2_gain"


def l2_gain(composed, result) -> list[dict]:
    """The L2 gain from w to e on each window of ``result`` (a run of ``composed``): one
    dict per window, ``t0`` and ``T`` [s], ``e_norm_Q``, ``w_norm``, ``gain``,
    ``eq44_holds``, ``inside_residual_set`` (the AVERAGE split)."""
    from modarm.decomposition import Decomposition, LocalSplit
    from modarm.hinf.report import hinf_check

    plant = composed.case.robot.plant
    rep = hinf_check(
        result, composed.controller, [Decomposition.from_plant(plant, LocalSplit.AVERAGE)]
    )
    return [
        {
            "t0": w.t0,
            "T": w.t_end,
            "e_norm_Q": w.e_norm,
            "w_norm": w.w_norm,
            "gain": w.gain,
            "eq44_holds": w.holds,
            "inside_residual_set": w.inside_residual_set,
        }
        for w in rep.split(LocalSplit.AVERAGE).windows
    ]


def measure(names: tuple[str, ...], composed, result, error: str | None) -> dict:
    """``{name: value}`` of each measure in ``names`` (None for a diverged run)."""
    out: dict = {}
    for name in names:
        if error is not None or result is None:
            out[name] = None
        elif name == Measure.L2_GAIN.value:
            out[name] = l2_gain(composed, result)
    return out
