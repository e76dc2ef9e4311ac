"""The local terms of eq. (2): M_i(q_i), C_i(q_i, qd_i) qd_i and G_i(q_i).

Each joint i of eq. (1) is split into a local subsystem and an interconnection, eq. (2)::

    M_i(q_i) qdd_i + C_i(q_i, qd_i) qd_i + G_i(q_i) + Z_i(q, qd, qdd) = u_i        (2)

The paper says only "the terms depending only on local variables". modarm makes this
precise in two named ways (:class:`LocalSplit`):

``AVERAGE`` (default): a local term is *the part of the full expression that does not
depend on the other joints*, i.e. its mean over the angles of all other revolute joints
(uniform on the circle, independently), with the other joints' velocities and
accelerations set to zero and the other prismatic joints held at their nominal value::

    M_i(q_i)       = < M_ii(q) >_others
    C_i(q_i, qd_i) = k_i(q_i) qd_i,   k_i(q_i) = < Gamma_iii(q) >_others
                     (Gamma_iii = (C(q, e_i) e_i)_i = 1/2 dM_ii/dq_i, the Christoffel symbol,
                     so C_i qd_i = k_i qd_i^2 is the full Coriolis term with qd_j = 0, j != i)
    G_i(q_i)       = < G_i(q) >_others

For configuration a of the paper this gives M_1 = 0.6066, C_1 = 0, G_1 = -17.64 sin q1
and leaves 0.36 cos(q2) qdd_1 and -5.88 sin(q1 + q2) in Z_1, the reading of eq. (3).

In any kinematic tree the subtree driven by joint i moves rigidly about (along) axis i,
so M_ii(q) does not depend on q_i: with either split M_i is a constant and C_i = 0. They
are still computed in general form, and ``modarm verify`` checks the Christoffel relation.

``FROZEN``: the same expressions with every other joint frozen at a nominal pose
(``nominal``, default zero clipped into the joint limits) instead of averaged.

Exactness of the average. A revolute angle q_k enters the kinematics only through the
joint rotation, whose entries are linear in (cos q_k, sin q_k); the spatial adjoint
of a chain of joint transforms is a product of such factors. Hence each column of a
body Jacobian is of trigonometric degree <= 1 in every angle, each entry of
M(q) = sum_b J_b^T I_b J_b is of degree <= 2 in every angle, the Christoffel symbols
(derivatives of M) are of degree <= 2, and G(q) = dV/dq with V = sum_b m_b g . p_b is of
degree <= 1. The mean of exp(i k theta) over N equispaced points 2 pi m / N is exact
(zero) for 0 < |k| < N, so the tensor grid with **N = 3 points per other revolute angle
is exact for degree <= 2**. In the joint's own coordinate the local term is again of
degree <= 2, so **5 equispaced samples determine it exactly** (:class:`LocalFunction`,
discrete Fourier transform); a prismatic joint's own local terms are polynomials of
degree <= 2 in its displacement, fitted exactly from 3 samples (5 are used).

Cost: 5 * 3^(r_i) Pinocchio RNEA evaluations per joint and term, r_i the number of other
revolute joints (729 * 5 for a 7-DOF arm: milliseconds with ``rneaInParallel``). The grid
is evaluated in chunks; above ``QuadratureSpec.max_evaluations`` a DecompositionError
suggests the FROZEN split or fewer points. ``modarm verify`` recomputes the split with
4 points per other angle and 7 own samples and checks that nothing changes (a degree
above 2 would alias differently on the two grids).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from modarm.decomposition.local_function import JointKind, LocalFunction, sample_points
from modarm.errors import DecompositionError, DimensionError
from modarm.plant.plant import Plant

_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")
_PRISMATIC = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


class LocalSplit(Enum):
    """How the local terms of eq. (2) are separated from the interconnection Z_i."""

    AVERAGE = "average"
    FROZEN = "frozen"


@dataclass(frozen=True)
class QuadratureSpec:
    """Sample counts of the exact averaging scheme.

    Attributes:
        other_points: grid points per other revolute angle (>= 3 is exact, see module doc).
        own_points: samples in the joint's own coordinate (odd, >= 5 is exact).
        prismatic_step: sample spacing for prismatic own coordinates [m].
        max_evaluations: refuse grids larger than this many RNEA calls per joint and term.
        chunk: rows per batched Pinocchio call.
    """

    other_points: int = 3
    own_points: int = 5
    prismatic_step: float = 0.1
    max_evaluations: int = 2_000_000
    chunk: int = 50_000

    def __post_init__(self) -> None:
        if self.other_points < 1:
            raise DecompositionError(f"other_points must be >= 1, got {self.other_points}")
        if self.own_points < 1 or self.own_points % 2 == 0:
            raise DecompositionError(f"own_points must be odd and >= 1, got {self.own_points}")
        if not self.prismatic_step > 0.0:
            raise DecompositionError(f"prismatic_step must be > 0, got {self.prismatic_step}")
        if self.chunk < 1 or self.max_evaluations < 1:
            raise DecompositionError("chunk and max_evaluations must be >= 1")


def joint_kinds(plant: Plant) -> tuple[JointKind, ...]:
    """Kind of each actuated joint, in q order; only 1-DOF revolute/prismatic joints."""
    kinds = []
    for jid in range(1, plant.model.njoints):
        joint = plant.model.joints[jid]
        short = joint.shortname()
        name = plant.model.names[jid]
        if joint.nv != 1 or joint.nq != 1:
            raise DecompositionError(
                f"{short} has nq={joint.nq}, nv={joint.nv}; the split of eq. (2) needs 1-DOF "
                "joints (valid: revolute, prismatic)",
                joint=name,
            )
        if short in _REVOLUTE:
            kinds.append(JointKind.REVOLUTE)
        elif short in _PRISMATIC:
            kinds.append(JointKind.PRISMATIC)
        else:
            raise DecompositionError(
                f"unsupported joint type {short}; valid: {', '.join(_REVOLUTE + _PRISMATIC)}",
                joint=name,
            )
    return tuple(kinds)


def default_nominal(plant: Plant) -> np.ndarray:
    """Zero clipped into the joint limits, shape (n,) [rad or m]."""
    lo = np.where(np.isfinite(plant.lower_limits), plant.lower_limits, -np.inf)
    hi = np.where(np.isfinite(plant.upper_limits), plant.upper_limits, np.inf)
    hi = np.maximum(hi, lo)
    return np.clip(np.zeros(plant.n), lo, hi)


@dataclass(frozen=True)
class LocalTerms:
    """The local terms of eq. (2) for every joint, each a :class:`LocalFunction` of q_i.

    Attributes:
        split: how the terms were separated.
        joint_names: joint names in q order.
        kinds: joint kinds in q order.
        nominal: pose of the held / frozen joints, shape (n,) [rad or m].
        mass: M_i(q_i) [kg.m^2 or kg].
        coriolis: k_i(q_i) with C_i(q_i, qd_i) = k_i(q_i) qd_i [kg.m^2].
        gravity: G_i(q_i) [N.m or N].
        quadrature: the sample counts used.
    """

    split: LocalSplit
    joint_names: tuple[str, ...]
    kinds: tuple[JointKind, ...]
    nominal: tuple[float, ...]
    mass: tuple[LocalFunction, ...]
    coriolis: tuple[LocalFunction, ...]
    gravity: tuple[LocalFunction, ...]
    quadrature: QuadratureSpec

    def __post_init__(self) -> None:
        n = len(self.joint_names)
        for label, seq in (
            ("kinds", self.kinds),
            ("nominal", self.nominal),
            ("mass", self.mass),
            ("coriolis", self.coriolis),
            ("gravity", self.gravity),
        ):
            if len(seq) != n:
                raise DimensionError(f"LocalTerms.{label}", (n,), (len(seq),))
        if not isinstance(self.split, LocalSplit):
            raise DecompositionError(f"split must be a LocalSplit, got {self.split!r}")

    @property
    def n(self) -> int:
        """Number of joints."""
        return len(self.joint_names)

    def _columns(self, funcs: tuple[LocalFunction, ...], q: object, deriv: bool = False):
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.n,):
            raise DimensionError("q", f"(..., {self.n})", q.shape)
        cols = [(f.derivative if deriv else f)(q[..., i]) for i, f in enumerate(funcs)]
        return np.stack(cols, axis=-1)

    def mass_local(self, q: object) -> np.ndarray:
        """M_i(q_i) for every i; q shape (..., n) -> (..., n) [kg.m^2]."""
        return self._columns(self.mass, q)

    def mass_local_derivative(self, q: object) -> np.ndarray:
        """dM_i/dq_i (q_i); shape (..., n) -> (..., n)."""
        return self._columns(self.mass, q, deriv=True)

    def coriolis_factor(self, q: object) -> np.ndarray:
        """k_i(q_i), so that C_i(q_i, qd_i) qd_i = k_i(q_i) qd_i^2; (..., n) -> (..., n)."""
        return self._columns(self.coriolis, q)

    def gravity_local(self, q: object) -> np.ndarray:
        """G_i(q_i) for every i; (..., n) -> (..., n) [N.m]."""
        return self._columns(self.gravity, q)

    def torque(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """Local part of eq. (2), M_i qdd_i + C_i qd_i + G_i; shapes (..., n) [N.m]."""
        qd = np.asarray(qd, dtype=float)
        qdd = np.asarray(qdd, dtype=float)
        return self.mass_local(q) * qdd + self.coriolis_factor(q) * qd * qd + self.gravity_local(q)


def _grid(plant: Plant, kinds, nominal, i: int, split: LocalSplit, quad: QuadratureSpec):
    """Configurations (N_own, G, n) for joint i: own samples x grid of the other joints."""
    axes = []
    for j, kind in enumerate(kinds):
        if j == i:
            axes.append(sample_points(kind, quad.own_points, nominal[j], quad.prismatic_step))
        elif split is LocalSplit.AVERAGE and kind is JointKind.REVOLUTE:
            axes.append(2.0 * np.pi * np.arange(quad.other_points) / quad.other_points)
        else:
            axes.append(np.array([nominal[j]]))
    size = int(np.prod([a.size for a in axes]))
    if size > quad.max_evaluations:
        raise DecompositionError(
            f"the averaging grid needs {size} evaluations (> max_evaluations = "
            f"{quad.max_evaluations}); use --split frozen (LocalSplit.FROZEN) "
            "or fewer other_points",
            joint=plant.joint_names[i],
        )
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return np.moveaxis(mesh, i, 0).reshape(quad.own_points, -1, len(kinds))


def _rnea_column(
    plant: Plant, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, i: int, chunk: int
) -> np.ndarray:
    out = np.empty(q.shape[0])
    for s in range(0, q.shape[0], chunk):
        sl = slice(s, s + chunk)
        out[sl] = plant.inverse_dynamics_batch(q[sl], qd[sl], qdd[sl])[:, i]
    return out


def compute_local_terms(
    plant: Plant,
    split: LocalSplit = LocalSplit.AVERAGE,
    *,
    nominal: object = None,
    quadrature: QuadratureSpec | None = None,
) -> LocalTerms:
    """Compute the local terms of eq. (2) for every joint of ``plant`` (see module doc).

    Args:
        plant: the rigid-body plant of eq. (1).
        split: AVERAGE (mean over the other revolute angles) or FROZEN (other joints at
            ``nominal``).
        nominal: pose of frozen / held joints, shape (n,) [rad or m]; default
            :func:`default_nominal`.
        quadrature: sample counts; default :class:`QuadratureSpec()` (exact).

    Returns:
        the :class:`LocalTerms`.
    """
    if not isinstance(split, LocalSplit):
        raise DecompositionError(
            f"split must be a LocalSplit ({', '.join(s.name for s in LocalSplit)}), got {split!r}"
        )
    quad = quadrature or QuadratureSpec()
    kinds = joint_kinds(plant)
    n = plant.n
    if nominal is None:
        nom = default_nominal(plant)
    else:
        nom = np.asarray(nominal, dtype=float)
        if nom.shape != (n,):
            raise DimensionError("nominal", (n,), nom.shape)
    zero_g = Plant(plant.model.copy(), name=f"{plant.name}-no-gravity")
    zero_g.model.gravity.linear = np.zeros(3)
    mass, cor, grav = [], [], []
    for i in range(n):
        grid = _grid(plant, kinds, nom, i, split, quad)
        q = grid.reshape(-1, n)
        zeros = np.zeros_like(q)
        unit = np.zeros_like(q)
        unit[:, i] = 1.0
        shape = grid.shape[:2]
        m_ii = _rnea_column(zero_g, q, zeros, unit, i, quad.chunk).reshape(shape).mean(axis=1)
        g_iii = _rnea_column(zero_g, q, unit, zeros, i, quad.chunk).reshape(shape).mean(axis=1)
        g_i = _rnea_column(plant, q, zeros, zeros, i, quad.chunk).reshape(shape).mean(axis=1)
        kw = {"center": float(nom[i]), "scale": quad.prismatic_step}
        mass.append(LocalFunction.from_samples(kinds[i], m_ii, **kw))
        cor.append(LocalFunction.from_samples(kinds[i], g_iii, **kw))
        grav.append(LocalFunction.from_samples(kinds[i], g_i, **kw))
    return LocalTerms(
        split=split,
        joint_names=tuple(plant.joint_names),
        kinds=kinds,
        nominal=tuple(float(x) for x in nom),
        mass=tuple(mass),
        coriolis=tuple(cor),
        gravity=tuple(grav),
        quadrature=quad,
    )
