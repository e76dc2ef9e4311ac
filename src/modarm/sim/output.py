"""What the loop returns: the recorded arrays of a run and its metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.results.result import Trace


@dataclass(frozen=True, eq=False)
class LoopOutput(Trace):
    """What the loop returns (before the reference and the record are attached): the
    :class:`~modarm.results.result.Trace` t, q, qd, tau, t_z, z, and

    Attributes:
        steps: RK4 steps taken.
        metrics: the full-rate metrics (:func:`modarm.sim.loop.loop_metrics`).
        tau_cmd: the controller's command at ``t`` (N, n) [N.m] (None: ``tau``).
        q_sensed, qd_sensed: what the controller measured at ``t`` (N, n) (None: q, qd).

    ``t`` is every ``record_every`` steps (t[0] = 0); ``tau`` is the torque the drives apply
    (before the joint friction): in CONTINUOUS mode the first-stage torque tau(t_k, x_k) of
    the RK4 step starting at t_k (for the last sample, tau at the final state), in SAMPLED
    mode the torque over the step.
    """

    steps: int
    metrics: dict
    tau_cmd: np.ndarray | None = None
    q_sensed: np.ndarray | None = None
    qd_sensed: np.ndarray | None = None
