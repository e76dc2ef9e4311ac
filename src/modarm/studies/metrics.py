"""Per-run figures of the robustness study: tracking, saturation, chattering, energy.

All from recorded arrays on a uniform time grid t (N,) [s], per joint columns (N, n).
"""

from __future__ import annotations

import math

import numpy as np


def robustness_metrics(
    t: np.ndarray,
    e: np.ndarray,
    tau_cmd: np.ndarray,
    tau: np.ndarray,
    qd: np.ndarray,
    limit: np.ndarray,
    settle: float,
) -> dict:
    """The study's figures of one run.

    Args:
        t: times (N,) [s], uniform. e: tracking error q - y_r (N, n) [rad].
        tau_cmd: the controller's command (N, n) [N.m]. tau: the applied torque (N, n).
        qd: the true joint velocity (N, n) [rad/s].
        limit: the module's effort limit per joint (n,) [N.m] (+inf = none given).
        settle: the settling time [s]; the error figures use t >= settle.

    Returns:
        ``max_abs_e`` = max over t >= settle and joints of |e| [rad];
        ``rms_e`` = sqrt(mean over t >= settle and joints of e^2) [rad];
        ``saturated`` = fraction of samples where some joint's command exceeds its
        module effort limit, |tau_cmd_i| > tau_max_i (what a real drive cannot give);
        ``tv_per_s`` = sum_i sum_k |tau_i(t_{k+1}) - tau_i(t_k)| / (t_N - t_0) [N.m/s]
        (total variation of the applied torque per second: chattering);
        ``energy`` = integral of sum_i |tau_i qd_i| dt [J] (trapezoid; a drive that
        does not regenerate); ``peak_tau_cmd`` = max |tau_cmd| [N.m].
        Error figures are None when no sample is past ``settle``.
    """
    t = np.asarray(t, dtype=float)
    out: dict = {}
    sel = t >= settle - 1e-12
    if np.any(sel):
        es = e[sel]
        out["max_abs_e"] = float(np.max(np.abs(es)))
        out["rms_e"] = float(math.sqrt(np.mean(es**2)))
    else:
        out["max_abs_e"] = out["rms_e"] = None
    lim = np.asarray(limit, dtype=float).reshape(1, -1)
    out["saturated"] = float(np.mean(np.any(np.abs(tau_cmd) > lim, axis=1))) if t.size else 0.0
    span = float(t[-1] - t[0]) if t.size > 1 else 0.0
    tv = float(np.sum(np.abs(np.diff(tau, axis=0))))
    out["tv_per_s"] = tv / span if span > 0.0 else 0.0
    power = np.sum(np.abs(tau * qd), axis=1)
    out["energy"] = (
        float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t))) if t.size > 1 else 0.0
    )
    out["peak_tau_cmd"] = float(np.max(np.abs(tau_cmd))) if t.size else 0.0
    return out
