"""A scalar function of one joint coordinate, stored exactly by its coefficients.

The local terms of eq. (2) (M_i(q_i), the Coriolis factor of C_i(q_i, qd_i) and
G_i(q_i)) are functions of the single coordinate q_i. For a revolute joint they are
trigonometric polynomials of low degree in q_i, for a prismatic joint ordinary
polynomials of low degree in q_i (see :mod:`modarm.decomposition.local_terms` for the
degree bound). Such a function is determined exactly by a few samples:

* revolute, degree D: N = 2 D + 1 samples at q_k = 2 pi k / N determine the
  coefficients of ``a_0 + sum_d (a_d cos(d q) + b_d sin(d q))`` (discrete Fourier
  transform, exact when the true degree is <= D);
* prismatic, degree N - 1: N samples at ``center + scale * (k - (N - 1) / 2)``
  determine the polynomial in ``(q - center) / scale`` (Vandermonde solve).

Evaluating the stored form costs a few flops, so the split of eq. (2)-(3) can be
evaluated along long trajectories without calling Pinocchio again.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from modarm.errors import DecompositionError


class JointKind(Enum):
    """Kind of a one-degree-of-freedom joint."""

    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"


def sample_points(
    kind: JointKind, count: int, center: float = 0.0, scale: float = 1.0
) -> np.ndarray:
    """Abscissae at which a :class:`LocalFunction` of ``count`` coefficients is sampled.

    Args:
        kind: joint kind.
        count: number of samples (odd for revolute joints).
        center: prismatic only, the nominal displacement [m].
        scale: prismatic only, the sample spacing [m].

    Returns:
        shape (count,) [rad] or [m].
    """
    if count < 1:
        raise DecompositionError(f"need at least one sample, got {count}")
    if kind is JointKind.REVOLUTE:
        if count % 2 == 0:
            raise DecompositionError(f"revolute sample count must be odd, got {count}")
        return 2.0 * np.pi * np.arange(count) / count
    return center + scale * (np.arange(count) - (count - 1) / 2.0)


@dataclass(frozen=True)
class LocalFunction:
    """phi(q) for one joint coordinate q, stored by coefficients.

    Attributes:
        kind: REVOLUTE (trigonometric polynomial) or PRISMATIC (polynomial).
        coefficients: revolute ``(a_0, a_1, b_1, ..., a_D, b_D)``; prismatic
            ``(c_0, ..., c_K)`` of ``sum_k c_k ((q - center) / scale)^k``.
        center: prismatic expansion point [m] (ignored for revolute).
        scale: prismatic length scale [m] (ignored for revolute).
    """

    kind: JointKind
    coefficients: tuple[float, ...]
    center: float = 0.0
    scale: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.kind, JointKind):
            raise DecompositionError(f"kind must be a JointKind, got {self.kind!r}")
        if len(self.coefficients) < 1:
            raise DecompositionError("a LocalFunction needs at least one coefficient")
        if self.kind is JointKind.REVOLUTE and len(self.coefficients) % 2 == 0:
            raise DecompositionError(
                f"revolute coefficients must be (a0, a1, b1, ...), got {len(self.coefficients)}"
            )
        if not self.scale > 0.0:
            raise DecompositionError(f"scale must be > 0, got {self.scale}")
        if not np.all(np.isfinite(self.coefficients)):
            raise DecompositionError("non-finite coefficient")

    @classmethod
    def from_samples(
        cls, kind: JointKind, values: object, center: float = 0.0, scale: float = 1.0
    ) -> LocalFunction:
        """Exact coefficients from samples taken at :func:`sample_points`.

        Args:
            kind: joint kind.
            values: phi at ``sample_points(kind, N, center, scale)``, shape (N,).
        """
        v = np.asarray(values, dtype=float).ravel()
        n = v.size
        if kind is JointKind.REVOLUTE:
            theta = sample_points(kind, n)
            coef = [float(v.mean())]
            for d in range(1, (n - 1) // 2 + 1):
                coef.append(float(2.0 * np.mean(v * np.cos(d * theta))))
                coef.append(float(2.0 * np.mean(v * np.sin(d * theta))))
            return cls(kind, tuple(coef))
        x = (sample_points(kind, n, center, scale) - center) / scale
        c = np.linalg.solve(np.vander(x, n, increasing=True), v)
        return cls(kind, tuple(float(ci) for ci in c), center=center, scale=scale)

    @property
    def degree(self) -> int:
        """Trigonometric (revolute) or polynomial (prismatic) degree of the stored form."""
        if self.kind is JointKind.REVOLUTE:
            return (len(self.coefficients) - 1) // 2
        return len(self.coefficients) - 1

    def __call__(self, q: object) -> np.ndarray:
        """phi(q), same shape as q."""
        q = np.asarray(q, dtype=float)
        c = self.coefficients
        if self.kind is JointKind.REVOLUTE:
            out = np.full(q.shape, c[0])
            for d in range(1, self.degree + 1):
                out = out + c[2 * d - 1] * np.cos(d * q) + c[2 * d] * np.sin(d * q)
            return out
        x = (q - self.center) / self.scale
        return np.polynomial.polynomial.polyval(x, np.asarray(c))

    def derivative(self, q: object) -> np.ndarray:
        """d phi / d q, same shape as q [per rad or per m]."""
        q = np.asarray(q, dtype=float)
        c = self.coefficients
        if self.kind is JointKind.REVOLUTE:
            out = np.zeros(q.shape)
            for d in range(1, self.degree + 1):
                out = out + d * (-c[2 * d - 1] * np.sin(d * q) + c[2 * d] * np.cos(d * q))
            return out
        x = (q - self.center) / self.scale
        dc = np.polynomial.polynomial.polyder(np.asarray(c))
        return np.polynomial.polynomial.polyval(x, dc) / self.scale

    def minimum_on_grid(self, count: int = 721) -> float:
        """min phi over a fine grid: the full circle (revolute) or center +- 10 scale."""
        if self.kind is JointKind.REVOLUTE:
            q = np.linspace(-np.pi, np.pi, count)
        else:
            q = self.center + self.scale * np.linspace(-10.0, 10.0, count)
        return float(np.min(self(q)))
