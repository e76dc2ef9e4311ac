"""The robustness figures on signals with closed-form values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from modarm.studies.metrics import robustness_metrics


def test_metrics_closed_forms():
    t = np.linspace(0.0, 2.0, 200_001)
    a, f = 3.0, 5.0  # a whole number of periods: TV = 4 a f per second
    tau = np.stack([a * np.sin(2 * math.pi * f * t), np.full_like(t, 2.0)], axis=1)
    qd = np.stack([np.zeros_like(t), np.full_like(t, -0.5)], axis=1)
    e = np.stack([0.1 * np.exp(-t), np.zeros_like(t)], axis=1)
    cmd = tau.copy()
    m = robustness_metrics(t, e, cmd, tau, qd, np.array([a * math.sqrt(0.5), math.inf]), 1.0)
    assert m["tv_per_s"] == pytest.approx(4 * a * f, rel=1e-6)
    assert m["energy"] == pytest.approx(2.0 * 0.5 * 2.0, rel=1e-12)  # |2 * -0.5| over 2 s
    assert m["max_abs_e"] == pytest.approx(0.1 * math.exp(-1.0), rel=1e-12)
    sel = t >= 1.0
    rms = math.sqrt(np.mean(np.concatenate([(0.1 * np.exp(-t[sel])) ** 2, np.zeros(sel.sum())])))
    assert m["rms_e"] == pytest.approx(rms, rel=1e-12)
    # |sin| > sqrt(1/2) half of the time
    assert m["saturated"] == pytest.approx(0.5, abs=1e-4)
    assert m["peak_tau_cmd"] == pytest.approx(a, rel=1e-9)


def test_no_sample_after_settling():
    t = np.linspace(0, 1, 11)
    z = np.zeros((11, 1))
    m = robustness_metrics(t, z, z, z, z, np.array([1.0]), 5.0)
    assert m["max_abs_e"] is None and m["saturated"] == 0.0 and m["tv_per_s"] == 0.0
