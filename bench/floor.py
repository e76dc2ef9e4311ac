"""The plant floor: the cost of the plant calls alone for a run.

Single run: 4 ``pinocchio.aba`` calls per RK4 step from Python on preallocated
inputs, exactly the calls the fast loop makes. Batched: 4 ``abaInParallel``
calls per step on the same persistent ModelPool and Fortran buffers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def aba_floor(model: pin.Model, n_steps: int, calls_per_step: int = 4):
    """A function doing ``calls_per_step x n_steps`` pin.aba calls (the single-run floor)."""
    data = model.createData()
    rng = np.random.default_rng(0)
    q = rng.uniform(-1.0, 1.0, model.nq)
    v = rng.uniform(-1.0, 1.0, model.nv)
    tau = rng.uniform(-1.0, 1.0, model.nv)
    aba = pin.aba
    total = calls_per_step * n_steps

    def run() -> None:
        for _ in range(total):
            aba(model, data, q, v, tau)

    return run


def batch_floor(loop, n_steps: int, calls_per_step: int = 4):
    """A function doing the plant calls alone of ``n_steps`` batched RK4 steps."""
    rng = np.random.default_rng(0)
    loop.Q[:] = rng.uniform(-1.0, 1.0, loop.Q.shape)
    loop.V[:] = rng.uniform(-1.0, 1.0, loop.V.shape)
    loop.T[:] = rng.uniform(-1.0, 1.0, loop.T.shape)
    plant = loop.plant
    total = calls_per_step * n_steps

    def run() -> None:
        for _ in range(total):
            plant()

    return run
