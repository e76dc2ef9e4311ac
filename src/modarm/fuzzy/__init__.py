"""Fuzzy logic systems of the decentralized controller (eq. 10-12).

See :mod:`modarm.fuzzy.basis` for the ``xi(x)`` contract.
"""

from modarm.fuzzy.basis import FuzzyBasis
from modarm.fuzzy.membership import (
    PAPER_SET_COUNT,
    MembershipKind,
    MembershipSets,
    default_q_sets,
    default_qd_sets,
    default_s_sets,
)
from modarm.fuzzy.rules import RuleBase

__all__ = [
    "PAPER_SET_COUNT",
    "FuzzyBasis",
    "MembershipKind",
    "MembershipSets",
    "RuleBase",
    "default_q_sets",
    "default_qd_sets",
    "default_s_sets",
]
