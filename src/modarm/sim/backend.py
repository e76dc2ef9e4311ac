"""Backend registry: the FAST integrator is plugged in here.

CONTRACT for a fast backend (registered with :func:`register_fast_backend`)::

    loop(plant, controller, x0, config) -> LoopOutput

with the exact semantics of :func:`modarm.sim.reference.run_reference_loop`:
classic RK4 at fixed step ``config.step`` on x = [q, qd, z], the torque recomputed
at every stage (CONTINUOUS) or held per sample (SAMPLED), plant acceleration
``pinocchio.aba(model, data, q, qd, tau + friction(qd))`` with
friction(qd) = -(damping qd + coulomb sgn(qd)), the same recording and divergence
rules, raising :class:`modarm.errors.SimulationDivergedError`. It must reproduce
the reference to 1e-9 rad at the same step. It may raise ``NotImplementedError``
for controllers it does not support; :func:`modarm.sim.simulate` then reports it.
"""

from __future__ import annotations

import contextlib
import importlib
from collections.abc import Callable

from modarm.errors import SimulationError

_FAST: Callable | None = None
_TRIED_IMPORT = False


def register_fast_backend(loop: Callable) -> None:
    """Install the FAST loop (see the module docstring for its contract)."""
    global _FAST
    _FAST = loop


def fast_backend() -> Callable:
    """The registered FAST loop.

    If none is registered yet, :mod:`modarm.fast` (which registers itself on import)
    is imported once.

    Raises:
        SimulationError: no fast backend is available.
    """
    global _TRIED_IMPORT
    if _FAST is None and not _TRIED_IMPORT:
        _TRIED_IMPORT = True
        with contextlib.suppress(ImportError):
            importlib.import_module("modarm.fast")
    if _FAST is None:
        raise SimulationError(
            "backend FAST is not available: no fast integrator has been registered "
            "(modarm.sim.backend.register_fast_backend); valid backends now: REFERENCE"
        )
    return _FAST
