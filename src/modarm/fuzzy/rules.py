"""Rule bases of the fuzzy logic systems (section IV of the paper)."""

from __future__ import annotations

import enum


class RuleBase(enum.Enum):
    """How the fuzzy sets of a two-input system are combined into rules.

    * ``PAIRED`` (the paper's): L rules "if q_i is F^l_1 and qd_i is F^l_2 then
      f_hat_i is Y^l", l = 1..L; both inputs need the same number of sets.
    * ``GRID``: the full L1 x L2 grid "if q_i is F^j_1 and qd_i is F^k_2", rule
      index l = j * L2 + k (row-major, j over the first input).

    Single-input systems (g_hat_i, p_hat_i) have one rule per set either way.
    """

    PAIRED = "paired"
    GRID = "grid"
