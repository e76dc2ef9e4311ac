"""Controllers: the decentralized adaptive fuzzy law (eq. 14, 26-30) and baselines.

See :mod:`modarm.control.base` for the interface the simulator uses.
"""

from modarm.control.base import Controller
from modarm.control.baselines import (
    ComputedTorqueController,
    GainSet,
    PDController,
    baseline_gains,
)
from modarm.control.decentralized import DecentralizedController
from modarm.control.joint import (
    JointController,
    JointMeasurement,
    JointOutput,
    JointReference,
    sgn,
)
from modarm.control.kind import ControllerKind
from modarm.control.params import ControllerParams, FuzzyConfig, RobustModification
from modarm.control.riccati import riccati_residual, solve_riccati_like

__all__ = [
    "ComputedTorqueController",
    "Controller",
    "ControllerKind",
    "ControllerParams",
    "DecentralizedController",
    "FuzzyConfig",
    "GainSet",
    "JointController",
    "JointMeasurement",
    "JointOutput",
    "JointReference",
    "PDController",
    "RobustModification",
    "baseline_gains",
    "riccati_residual",
    "sgn",
    "solve_riccati_like",
]
