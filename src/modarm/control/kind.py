"""Which controller family a run uses: the one :class:`ControllerKind` of the project.

The CLI (``modarm simulate --controller``), the experiments (:mod:`modarm.sim.experiments`),
the studio and the benchmark's suites (the sweep is one) all use this enum; a results
database keeps the names the sweep's former engine stored for two members (``paper``,
``computed_torque``), which its report reads as these
(:data:`modarm.benchmark.dof_report.FORMER_NAMES`).
"""

from __future__ import annotations

import enum


class ControllerKind(enum.Enum):
    """Controller families.

    * ``FUZZY``: the decentralized adaptive fuzzy controller, eq. (14), (26)-(30).
    * ``PD``: independent-joint PD baseline.
    * ``PID``: independent-joint PID with anti-windup (back-calculation).
    * ``CT``: computed torque, the model-based baseline (on its own model: exact M, C, G
      unless a model error is asked for).

    ``PAPER`` and ``COMPUTED_TORQUE`` are aliases of ``FUZZY`` and ``CT`` (spellings
    that ``bench/sweep_subset.py`` uses); iteration lists the four members only.
    """

    FUZZY = "fuzzy"
    PD = "pd"
    PID = "pid"
    CT = "ct"
    PAPER = "fuzzy"  # alias of FUZZY
    COMPUTED_TORQUE = "ct"  # alias of CT
