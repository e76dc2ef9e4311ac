"""Joint references that respect an assembly's joint limits.

For joint i with limits [lo_i, hi_i] the reference is

    q_ref_i(t) = c_i + a_i sin(w_i t + phi_i)

with c_i the middle of the range (0 for a joint without finite limits), a_i =
min(amplitude, limit_fraction (hi_i - lo_i) / 2), w_i = 1 + 0.5 (i mod 3)
[rad/s] and phi_i = 0.7 i [rad]. So lo_i <= q_ref_i(t) <= hi_i for all t, and
q_ref, its velocity and acceleration are bounded (Assumption 1 of the paper).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.errors import TrajectoryError


@dataclass(frozen=True)
class SineReference:
    """Per-joint sine reference about the joint-range centres.

    Attributes:
        center: c, shape (n,) [rad].
        amplitude: a, shape (n,) [rad].
        omega: w, shape (n,) [rad/s].
        phase: phi, shape (n,) [rad].
    """

    center: np.ndarray
    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray

    def __post_init__(self) -> None:
        n = np.shape(self.center)
        for name in ("amplitude", "omega", "phase"):
            if np.shape(getattr(self, name)) != n:
                raise TrajectoryError(
                    f"reference '{name}' has shape {np.shape(getattr(self, name))}, expected {n}"
                )

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q_ref, qd_ref, qdd_ref) at time t [s], each shape (n,)."""
        arg = self.omega * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        return (
            self.center + self.amplitude * s,
            self.amplitude * self.omega * c,
            -self.amplitude * self.omega**2 * s,
        )


def limited_sine_reference(
    lower: np.ndarray, upper: np.ndarray, *, amplitude: float = 0.5, limit_fraction: float = 0.8
) -> SineReference:
    """The reference of the module docstring for joints with limits ``lower``/``upper`` [rad].

    Raises:
        TrajectoryError: a joint has lower > upper, or a zero range.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    n = lower.shape[0]
    finite = np.isfinite(lower) & np.isfinite(upper) & (np.abs(upper - lower) < 1e6)
    bad = np.flatnonzero(finite & (upper <= lower))
    if bad.size:
        i = int(bad[0])
        raise TrajectoryError(f"joint {i}: limits [{lower[i]}, {upper[i]}] leave no range to track")
    center = np.where(finite, 0.5 * (lower + upper), 0.0)
    half = np.where(finite, 0.5 * (upper - lower), np.inf)
    amp = np.minimum(amplitude, limit_fraction * half)
    idx = np.arange(n)
    return SineReference(center=center, amplitude=amp, omega=1.0 + 0.5 * (idx % 3), phase=0.7 * idx)
