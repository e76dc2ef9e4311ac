"""The fast closed loop: the decentralized controller and the plant compiled with numba.

Layout (one concept per file): :mod:`~modarm.fast.layout` packs the controller
parameters into flat arrays; :mod:`~modarm.fast.kernels` is the controller (eq. 10-14,
26-29) and the RK4 stage logic; :mod:`~modarm.fast.aba` the articulated-body
algorithm (eq. 1) compiled; :mod:`~modarm.fast.compiled` whole chunks of RK4 steps in
one compiled call; :mod:`~modarm.fast.loop` the Python driver and the FAST backend;
:mod:`~modarm.fast.batch` B runs in lockstep.

* :func:`fast_loop` - the FAST backend of :func:`modarm.sim.simulate` (registered on
  import with :func:`modarm.sim.backend.register_fast_backend`), CONTINUOUS and
  SAMPLED modes; reproduces the reference loop to 1e-9 rad at the same step. The
  plant is the compiled ABA (:class:`PlantKind` ``COMPILED``, the default when every
  joint is a 1-DOF revolute / prismatic joint) or ``pinocchio.aba`` called from Python
  at every RK4 stage between numba kernels (``PINOCCHIO``).
* :func:`simulate_fast` - ``simulate(..., config with Backend.FAST)`` in one call.
* :class:`BatchLoop` - B runs of one assembly in lockstep (different initial states,
  gains or references): the plant through ``pinocchio.abaInParallel`` with the
  controller vectorised across runs and joints, or the compiled plant, one thread
  per run.

Importing this package compiles nothing; the numba kernels are compiled on first
use (about half a minute) and cached on disk (``cache=True``).
"""

from __future__ import annotations

from modarm.fast.batch import BatchLoop, BatchResult
from modarm.fast.layout import Packed, batch_fpar, pack_controller, pack_params
from modarm.fast.loop import PlantKind, fast_loop, run_packed
from modarm.fast.simulate import simulate_fast
from modarm.sim.backend import register_fast_backend

register_fast_backend(fast_loop)

__all__ = [
    "BatchLoop",
    "BatchResult",
    "Packed",
    "PlantKind",
    "batch_fpar",
    "fast_loop",
    "pack_controller",
    "pack_params",
    "run_packed",
    "simulate_fast",
]
