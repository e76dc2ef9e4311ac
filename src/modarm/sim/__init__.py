"""Closed-loop simulation: fixed-step RK4 on [q, qd, z] (see :mod:`modarm.sim.reference`)."""

from modarm.sim.backend import register_fast_backend
from modarm.sim.config import BASELINE_STEP, DEFAULT_STEP, Backend, ControlMode, SimulationConfig
from modarm.sim.output import LoopOutput
from modarm.sim.simulate import simulate

__all__ = [
    "BASELINE_STEP",
    "DEFAULT_STEP",
    "Backend",
    "ControlMode",
    "LoopOutput",
    "SimulationConfig",
    "register_fast_backend",
    "simulate",
]
