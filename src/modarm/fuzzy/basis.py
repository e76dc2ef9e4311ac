"""Normalised fuzzy basis vectors xi (eq. 10-12).

A fuzzy logic system with singleton consequents theta_l, product inference and
centre-average defuzzification is

    y_hat(x) = sum_l theta_l prod_k mu^l_k(x_k) / sum_l prod_k mu^l_k(x_k)
             = theta^T xi(x)                                       (10)-(12)

with the normalised fuzzy basis vector

    xi_l(x) = prod_k mu^l_k(x_k) / sum_m prod_k mu^m_k(x_k),

so that xi_l >= 0 and sum_l xi_l = 1 whenever a rule fires; in particular a
system whose consequents are all ones outputs 1 (the paper's initial theta).
If the Gaussian products all underflow (an input more than ~38 widths beyond every
centre) xi is evaluated in the log domain instead (a softmax of the summed
log-grades), so it is always defined and the nearest rule dominates far outside
the centres. The computation is the controller's own (:mod:`modarm.fuzzy.kernels`),
so a fit of theta* uses exactly the basis the law uses. With triangular sets
and PAIRED rules it can happen that no rule fires (the two inputs fall in
different sets); then, by convention, xi(x) = 0 and the system outputs 0.

CONTRACT (used by the controller, the decomposition issue's least-squares fit
of theta*, and the fast path)::

    basis = FuzzyBasis((default_q_sets(), default_qd_sets()), RuleBase.PAIRED)
    basis.size                 # L, number of rules (= length of theta)
    basis.n_inputs             # number of scalar inputs (1 or 2)
    basis.xi(q_i, qd_i)        # (L,) float array, normalised basis at one point
    basis.xi_list(q_i, qd_i)   # the same values as a Python list
    basis.xi_batch(X)          # X (B, n_inputs) -> (B, L)
    basis.output(theta, *x)    # theta^T xi(x), float

Inputs are positional scalars in the order of ``sets``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from modarm.errors import ControllerConfigError, DimensionError
from modarm.fuzzy import kernels as K
from modarm.fuzzy.membership import MembershipSets
from modarm.fuzzy.rules import RuleBase
from modarm.fuzzy.tables import as_lists, law_scratch, rule_indices, set_table


@dataclass(frozen=True, eq=False)
class FuzzyBasis:
    """The fuzzy basis of one fuzzy logic system.

    Args:
        sets: membership sets of each input, 1 or 2 entries. All inputs of one
            system must use the same :class:`MembershipKind`.
        rules: rule base (ignored for one input).
    """

    sets: tuple[MembershipSets, ...]
    rules: RuleBase = RuleBase.PAIRED

    def __post_init__(self) -> None:
        sets = tuple(self.sets)
        if len(sets) not in (1, 2):
            raise ControllerConfigError(f"a fuzzy basis takes 1 or 2 inputs, got {len(sets)}")
        if not isinstance(self.rules, RuleBase):
            raise ControllerConfigError(
                f"rule base {self.rules!r} is not one of " + ", ".join(r.name for r in RuleBase)
            )
        kinds = {s.kind for s in sets}
        if len(kinds) != 1:
            raise ControllerConfigError(
                "all inputs of one fuzzy system must use the same membership kind, got "
                + ", ".join(sorted(k.name for k in kinds))
            )
        if len(sets) == 2 and self.rules is RuleBase.PAIRED and sets[0].count != sets[1].count:
            raise ControllerConfigError(
                f"PAIRED rules need the same number of sets on both inputs, got "
                f"{sets[0].count} ('{sets[0].name}') and {sets[1].count} ('{sets[1].name}'); "
                "use RuleBase.GRID or equal counts"
            )
        object.__setattr__(self, "sets", sets)
        tab = [set_table(s) for s in sets]
        rq, rqd = rule_indices(sets, self.rules) if len(sets) == 2 else ([], [])
        fz = K.FuzzyTables(tab[0], tab[-1], tab[0], rq, rqd)  # (q, qd) or (x, x)
        object.__setattr__(self, "_tables", as_lists(fz))
        object.__setattr__(self, "_arrays", _owned_arrays(fz))

    @property
    def n_inputs(self) -> int:
        """Number of scalar inputs."""
        return len(self.sets)

    @property
    def size(self) -> int:
        """Number of rules L (length of xi and of theta)."""
        if len(self.sets) == 1 or self.rules is RuleBase.PAIRED:
            return self.sets[0].count
        return self.sets[0].count * self.sets[1].count

    def xi_list(self, *x: float) -> list[float]:
        """Normalised fuzzy basis vector xi(x) as a Python list of L floats.

        Computed by the kernels the controller runs (:mod:`modarm.fuzzy.kernels`).

        Args:
            *x: the inputs as scalars, in the order of ``sets`` (e.g. q_i [rad],
                qd_i [rad/s] for f_hat_i).
        """
        if len(x) != len(self.sets):
            raise DimensionError("x", (len(self.sets),), (len(x),))
        tables = self._tables
        if len(self.sets) == 1:
            mu = [0.0] * self.sets[0].count
            K.membership_grades(tables.q, float(x[0]), mu)
            K.basis_1d(tables.q, float(x[0]), mu)
            return mu
        sc = law_scratch(tables, lists=True)
        K.membership_grades(tables.q, float(x[0]), sc.mu_q)
        K.membership_grades(tables.qd, float(x[1]), sc.mu_qd)
        K.basis_f(tables, float(x[0]), float(x[1]), sc)
        return sc.xi_f

    def xi(self, *x: float) -> np.ndarray:
        """Normalised fuzzy basis vector xi(x), shape (L,).

        Args:
            *x: the inputs as scalars, in the order of ``sets`` (e.g. q_i [rad],
                qd_i [rad/s] for f_hat_i).

        Returns:
            xi with xi_l >= 0 and sum xi_l = 1 (or all zeros when no triangular
            rule fires).
        """
        return np.array(self.xi_list(*x))

    def xi_batch(self, x: object) -> np.ndarray:
        """xi at B points: x shape (B, n_inputs) -> (B, L); row b equals ``xi(*x[b])`` bit
        for bit (the same kernels, compiled over the batch: :mod:`modarm.fuzzy.batch`)."""
        arr = np.asarray(x, dtype=float)
        if arr.ndim == 1 and self.n_inputs == 1:
            arr = arr[:, None]
        if arr.ndim != 2 or arr.shape[1] != self.n_inputs:
            raise DimensionError("x", f"(B, {self.n_inputs})", arr.shape)
        from modarm.fuzzy import batch

        out = np.empty((arr.shape[0], self.size))
        if len(self.sets) == 1:
            batch.xi_batch_1d(self._arrays.q, np.ascontiguousarray(arr[:, 0]), out)
        else:
            q, qd = np.ascontiguousarray(arr[:, 0]), np.ascontiguousarray(arr[:, 1])
            batch.xi_batch_2d(self._arrays, q, qd, out)
        return out

    def output(self, theta: object, *x: float) -> float:
        """theta^T xi(x): the fuzzy system's output (eq. 10-12)."""
        th = np.asarray(theta, dtype=float)
        if th.shape != (self.size,):
            raise DimensionError("theta", (self.size,), th.shape)
        return float(th @ self.xi(*x))

    def to_dict(self) -> dict:
        """JSON-serialisable description."""
        return {"rules": self.rules.value, "sets": [s.to_dict() for s in self.sets]}


def _owned_arrays(fz: K.FuzzyTables) -> K.FuzzyTables:
    """``fz`` with its own writable float / int64 arrays (one compiled signature)."""

    def own(st: K.SetTable) -> K.SetTable:
        return K.SetTable(
            int(st.kind),
            np.array(st.centres, dtype=float),
            np.array(st.inv_widths, dtype=float),
            np.array(st.ratios, dtype=float),
            float(st.delta),
            int(st.uniform),
        )

    return K.FuzzyTables(
        own(fz.q),
        own(fz.qd),
        own(fz.s),
        np.array(fz.rule_q, dtype=np.int64),
        np.array(fz.rule_qd, dtype=np.int64),
    )
