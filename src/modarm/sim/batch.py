"""A batch of closed-loop runs: a stack of single runs of the one compiled loop.

Run b of a batch *is* :func:`modarm.sim.simulate` with run b's data (same driver, same
checks, same recording, same record), so a batch returns what a single run returns, one
:class:`~modarm.results.result.SimulationResult` per run, and a diverging run is reported
exactly as it would be alone (the same :class:`~modarm.errors.SimulationDivergedError`,
its partial result in the batch); the other runs go on. The compiled driver releases the
GIL (``nogil``), so ``num_threads`` runs proceed in parallel threads.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np

from modarm.errors import DimensionError, SimulationDivergedError
from modarm.results.result import SimulationResult
from modarm.sim.config import SimulationConfig
from modarm.sim.simulate import simulate


@dataclass(frozen=True, eq=False)
class BatchResult(Sequence):
    """The runs of a batch, in order: a sequence of :class:`SimulationResult`.

    ``batch[b]`` is run b's result (for a diverged run its partial result, as
    ``err.partial`` of the single run; None if it diverged before its first sample).

    Attributes:
        runs: run b's result.
        errors: run b's divergence, or None.
    """

    runs: tuple[SimulationResult | None, ...]
    errors: tuple[SimulationDivergedError | None, ...]

    def __len__(self) -> int:
        return len(self.runs)

    def __getitem__(self, b):
        return self.runs[b]

    def __iter__(self) -> Iterator[SimulationResult | None]:
        return iter(self.runs)

    @property
    def diverged(self) -> np.ndarray:
        """(B,) bool."""
        return np.array([e is not None for e in self.errors])

    def stack(self, name: str) -> np.ndarray:
        """Array ``name`` (t, q, qd, tau, t_z, z, y, yd, ydd, tau_cmd, q_sensed, qd_sensed) of
        every run stacked, shape (B, ...); the runs must have the same length (none
        diverged)."""
        return np.stack([getattr(r, name) for r in self.runs])


def _per_run(
    count: int,
    x0: np.ndarray,
    config: SimulationConfig,
    actuation: object | Sequence[object | None] | None,
    seeds: Sequence[int] | None,
) -> tuple[tuple, list[SimulationConfig]]:
    """Each of the ``count`` runs' profile and configuration (progress off, its seed).

    Raises:
        DimensionError: ``x0`` (count, 2n + m), ``actuation`` or ``seeds`` does not have one
            entry per run.
    """
    if x0.ndim != 2 or x0.shape[0] != count:
        raise DimensionError("x0", f"({count}, 2n + m)", x0.shape)
    if isinstance(actuation, Sequence) and not isinstance(actuation, str):
        profiles = tuple(actuation)
        if len(profiles) != count:
            raise DimensionError("actuation profiles", (count,), (len(profiles),))
    else:
        profiles = (actuation,) * count
    quiet = replace(config, progress=False)
    if seeds is not None and len(seeds) != count:
        raise DimensionError("seeds", (count,), (len(seeds),))
    configs = [quiet] * count if seeds is None else [replace(quiet, seed=int(s)) for s in seeds]
    return profiles, configs


def run_batch(
    plant: object,
    controllers: Sequence[object],
    x0: np.ndarray,
    config: SimulationConfig,
    *,
    num_threads: int = 1,
    actuation: object | Sequence[object | None] | None = None,
    seeds: Sequence[int] | None = None,
    robot: object | None = None,
) -> BatchResult:
    """Run ``controllers[b]`` from ``x0[b]`` on ``plant`` for every b.

    Args:
        plant: the plant of every run.
        controllers: one controller per run (its reference, gains, fuzzy system).
        x0: (B, 2n + m) initial states [q0, qd0, z0].
        config: the settings of every run (the progress bar is off in a batch).
        num_threads: threads running the compiled loop side by side.
        actuation: the actuator / sensor profile (:mod:`modarm.actuation`) of every run,
            or one per run (a sequence of B profiles or None); None: ideal.
        seeds: run b's seed (its sensor noise, :attr:`SimulationConfig.seed`); None: the
            config's seed for every run.
        robot: for the records (as :func:`~modarm.sim.simulate`).

    Raises:
        DimensionError: ``x0``, ``actuation`` or ``seeds`` does not have one entry per
            controller.
    """
    x0 = np.asarray(x0, dtype=float)
    count = len(controllers)
    profiles, configs = _per_run(count, x0, config, actuation, seeds)
    n = plant.n

    def one(b: int) -> tuple[SimulationResult | None, SimulationDivergedError | None]:
        x = x0[b]
        try:
            res = simulate(
                plant,
                controllers[b],
                x[:n],
                x[n : 2 * n],
                configs[b],
                z0=x[2 * n :],
                robot=robot,
                extra={"batch_index": b},
                actuation=profiles[b],
            )
            return res, None
        except SimulationDivergedError as err:
            part = err.partial
            return (part if isinstance(part, SimulationResult) else None), err

    if num_threads <= 1:
        pairs = [one(b) for b in range(count)]
    else:
        with ThreadPoolExecutor(max_workers=num_threads) as pool:
            pairs = list(pool.map(one, range(count)))
    return BatchResult(tuple(p[0] for p in pairs), tuple(p[1] for p in pairs))
