"""From :class:`~modarm.control.params.ControllerParams` to the law's tables.

Tables of :mod:`~modarm.control.law`:

* :func:`gains_row` - the scalar parameters of one joint (K_i, P_i entries, r_i, the
  adaptation gains and the named deviations) as a row indexed by ``law.G_*``;
* :func:`fuzzy_tables` - the membership sets of q_i, qd_i and |s_i| and the rule base
  of f_hat_i as a :class:`~modarm.fuzzy.kernels.FuzzyTables`;

(:mod:`modarm.fuzzy.tables` builds the set tables and, ``as_lists``, their plain-Python
form.)
"""

from __future__ import annotations

import numpy as np

from modarm.control import law as L
from modarm.control.params import ControllerParams
from modarm.fuzzy.kernels import FuzzyTables
from modarm.fuzzy.tables import rule_indices, set_table


def gains_row(params: ControllerParams) -> np.ndarray:
    """The gains row of ``params``, shape (GAINS_SIZE,)."""
    g = np.zeros(L.GAINS_SIZE)
    g[L.G_K1], g[L.G_K2] = params.k
    g[L.G_P12], g[L.G_P22] = params.s_gains
    g[L.G_R] = params.r
    g[L.G_ETA_F], g[L.G_ETA_G], g[L.G_ETA_P] = params.eta_f, params.eta_g, params.eta_p
    rob = params.robust
    g[L.G_G_MIN] = rob.g_min if rob.g_min is not None else 0.0
    g[L.G_PROJECTION] = 1.0 if rob.g_min is not None else 0.0
    g[L.G_DEAD_ZONE] = rob.dead_zone
    g[L.G_SIGMA] = rob.sigma
    return g


def fuzzy_tables(params: ControllerParams) -> FuzzyTables:
    """The fuzzy systems of one joint (xi_f on (q, qd), xi_g on q, xi_p on |s|)."""
    bf, _, bp = params.fuzzy.bases()
    qs, qds = bf.sets
    (ss,) = bp.sets
    rq, rqd = rule_indices(bf.sets, bf.rules)
    return FuzzyTables(set_table(qs), set_table(qds), set_table(ss), rq, rqd)


def joint_state_size(fz: FuzzyTables) -> int:
    """Length of z_i = R + m_q + m_s."""
    return len(fz.rule_q) + len(fz.q.centres) + len(fz.s.centres)
