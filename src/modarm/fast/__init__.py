"""The fast closed loop: numba kernels for the controller, Pinocchio ABA for the plant.

* :func:`fast_loop` - the FAST backend of :func:`modarm.sim.simulate` (registered on
  import with :func:`modarm.sim.backend.register_fast_backend`); reproduces the
  reference loop to 1e-9 rad at the same step.
* :func:`simulate_fast` - ``simulate(..., config with Backend.FAST)`` in one call.
* :class:`BatchLoop` - B runs of one assembly in lockstep, the plant through
  ``pinocchio.abaInParallel``, the controller vectorised across runs and joints.

Importing this package compiles nothing; the numba kernels are compiled on first
use and cached on disk (``cache=True``).
"""

from __future__ import annotations

from modarm.fast.batch import BatchLoop, BatchResult
from modarm.fast.layout import Packed, batch_fpar, pack_controller, pack_params
from modarm.fast.loop import fast_loop, run_packed
from modarm.fast.simulate import simulate_fast
from modarm.sim.backend import register_fast_backend

register_fast_backend(fast_loop)

__all__ = [
    "BatchLoop",
    "BatchResult",
    "Packed",
    "batch_fpar",
    "fast_loop",
    "pack_controller",
    "pack_params",
    "run_packed",
    "simulate_fast",
]
