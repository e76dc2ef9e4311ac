"""Simulation results: arrays, the JSON record, .npz + .json files, and metrics.

A run is saved as ``run.npz`` (the arrays and the record) with ``run.json`` (the
record again: assembly name, file and sha256, controller with all its parameters,
simulation settings, package versions, seed, metrics); see :mod:`modarm.results.files`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from modarm.errors import ResultsFormatError

ARRAYS = ("t", "q", "qd", "tau", "t_z", "z", "y", "yd", "ydd")
SENSED_ARRAYS = ("tau_cmd", "q_sensed", "qd_sensed")
"""The actuator layer's arrays (:mod:`modarm.actuation`); a file without them reads them
as tau, q, qd."""
CHECK_TIMES = (1.0, 2.0, 5.0, 10.0, 20.0)
"""Times [s] at which |e| is reported (section IV table)."""
WINDOW = (5.0, 20.0)
"""Window [s] of the max / RMS error metrics (section IV) for runs of 20 s or longer."""


def error_window(duration: float) -> tuple[float, float]:
    """The error window of a run of ``duration`` [s]: :data:`WINDOW`, or for a shorter run
    [T / 4, T] (the last three quarters), so that a short run is not summarised by nothing."""
    if duration >= WINDOW[1]:
        return WINDOW
    return (0.25 * duration, duration)


def package_versions() -> dict[str, str]:
    """Versions of modarm and of the numerical packages the run used."""
    import importlib.metadata as md

    out = {}
    for pkg in ("modarm", "pin", "numpy", "scipy"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "unknown"
    return out


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One closed-loop run.

    Attributes:
        t: times (N,) [s]. q, qd: joint states (N, n) [rad, rad/s].
        tau: the torque the drives apply (N, n) [N.m] (:mod:`modarm.actuation`).
        t_z, z: controller state record (Nz,), (Nz, m).
        y, yd, ydd: the reference at ``t``, (N, n).
        record: JSON-serialisable metadata (see the module docstring).
        tau_cmd: the controller's command (N, n) [N.m] (None: ``tau``, the ideal profile).
        q_sensed, qd_sensed: what the controller measured (N, n) (None: q, qd).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray
    t_z: np.ndarray
    z: np.ndarray
    y: np.ndarray
    yd: np.ndarray
    ydd: np.ndarray
    record: dict = field(default_factory=dict)
    tau_cmd: np.ndarray | None = None
    q_sensed: np.ndarray | None = None
    qd_sensed: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name, same in (("tau_cmd", "tau"), ("q_sensed", "q"), ("qd_sensed", "qd")):
            if getattr(self, name) is None:
                object.__setattr__(self, name, getattr(self, same))

    @property
    def n(self) -> int:
        return int(self.q.shape[1])

    @property
    def e(self) -> np.ndarray:
        """Tracking error e_i0 = q_i - y_ir, shape (N, n) [rad]."""
        return self.q - self.y

    @property
    def ed(self) -> np.ndarray:
        """Velocity error, shape (N, n) [rad/s]."""
        return self.qd - self.yd

    def metrics(self) -> dict:
        """Section IV table for this run, computed at every step inside the loop.

        Returns:
            dict with ``window`` [s] (:func:`error_window`), per joint ``max_abs_e`` and
            ``rms_e`` over the window [rad], ``abs_e_at`` {t: |e(t)|} at the step nearest
            each check time inside the run, ``peak_tau`` max |tau| over the run [N.m]
            (see :func:`modarm.sim.loop.loop_metrics`).

        Raises:
            ResultsFormatError: the record holds no metrics (a file written without them).
        """
        if "metrics" not in self.record:
            raise ResultsFormatError(
                "this result has no metrics in its record (they are computed inside the "
                "simulation loop)"
            )
        return self.record["metrics"]

    # --- files ------------------------------------------------------------------------------

    def save(self, path: str | Path) -> tuple[Path, Path]:
        """Write ``<stem>.npz`` (arrays + record) and ``<stem>.json`` (the record); returns both.

        See :mod:`modarm.results.files` (one atomic unit, stem kept exactly as given).
        """
        from modarm.results.files import save_result

        names = ARRAYS + SENSED_ARRAYS
        return save_result({k: getattr(self, k) for k in names}, self.record, path)

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a run written by :meth:`save` (give either file or the stem).

        Raises:
            ResultsFormatError: missing, corrupt or mismatched files.
        """
        from modarm.results.files import load_result

        try:
            arrays, record = load_result(path, ARRAYS + SENSED_ARRAYS)
        except ResultsFormatError:  # written before the actuator layer: tau, q, qd
            arrays, record = load_result(path, ARRAYS)
        return cls(**arrays, record=record)
