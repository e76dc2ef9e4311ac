"""B closed-loop runs of one assembly in lockstep (different initial states, gains or references).

Per RK4 stage: one numba kernel over all runs and joints (stage state, controller
(14), adaptive laws (27)-(29), see :func:`modarm.fast.kernels.batch_stage`), then one
``pinocchio.abaInParallel`` call on a persistent ``ModelPool`` writing into a
preallocated Fortran-ordered (n, B) buffer. The run-major C arrays (B, n) of the
kernels are exactly the transposes of those Fortran buffers, so no copy is made.
Same arithmetic as :mod:`modarm.fast.loop`, so run b of a batch reproduces the
single run with the same data.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from modarm.errors import DimensionError, SimulationDivergedError
from modarm.fast import kernels as K
from modarm.fast.aba import W_SIZE, compile_model
from modarm.fast.compiled import run_batch_chunk
from modarm.fast.layout import Packed
from modarm.fast.loop import CHUNK, PlantKind, step_grid

BatchRefGrid = Callable[[np.ndarray], np.ndarray]
"""Vectorised reference: times (G,) [s] -> (G, 3n) shared, or (B, G, 3n) one per run."""


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Output of a batched run.

    Attributes:
        t: saved times, shape (S,) [s].
        x: saved states [q, qd, z], shape (B, S, 2n + nz).
        u: controller torque (14), shape (B, S, n) [N.m].
        steps: RK4 steps taken.
    """

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    steps: int


class BatchLoop:
    """Preallocated buffers for B runs of one model; :meth:`run` integrates them.

    An instance owns its buffers (not thread-safe: one instance per thread).

    Args:
        model: Pinocchio model (nq == nv == n).
        packed: controller layout shared by all runs.
        batch: number of runs B.
        num_threads: threads of ``abaInParallel`` and of the numba kernels.
        plant: ``PlantKind.PINOCCHIO`` (default): one ``abaInParallel`` call per RK4 stage
            for all runs, between numba kernels for the controller; ``PlantKind.COMPILED``:
            the compiled ABA, every run's whole chunk of steps on one thread (no Python
            per stage; :mod:`modarm.fast.compiled`); ``AUTO`` is PINOCCHIO here.
    """

    def __init__(
        self,
        model: pin.Model,
        packed: Packed,
        batch: int,
        *,
        num_threads: int = 1,
        plant: PlantKind = PlantKind.PINOCCHIO,
    ) -> None:
        if batch < 1:
            raise DimensionError("batch", ">= 1", (batch,))
        self.model = model
        self.packed = packed
        self.batch = batch
        self.num_threads = max(1, int(num_threads))
        n, ns = packed.n, packed.ns
        self.pool = pin.ModelPool(model, max(self.num_threads, 1))
        self.WB = np.zeros((batch, 9, max(ns, packed.scratch)))
        self.X = self.WB[:, 0, :ns]  # (B, ns) view of the states
        self.Q = np.zeros((batch, n))
        self.V = np.zeros((batch, n))
        self.T = np.zeros((batch, n))
        self.U = np.zeros((batch, n))
        self.A = np.zeros((batch, n))
        # Fortran (n, B) views for abaInParallel: the transposes of the C (B, n) buffers
        self.Qf, self.Vf, self.Tf, self.Af = self.Q.T, self.V.T, self.T.T, self.A.T
        self.plant_kind = PlantKind.PINOCCHIO if plant is PlantKind.AUTO else plant
        self.cm = compile_model(model) if self.plant_kind is PlantKind.COMPILED else None
        if self.cm is not None:
            self.WK = np.zeros((batch, self.cm.n, W_SIZE))
            self.ACC = np.zeros((batch, 12))

    def plant(self) -> None:
        """A = ABA(Q, V, T) for all runs, in place."""
        pin.abaInParallel(self.num_threads, self.pool, self.Qf, self.Vf, self.Tf, self.Af)

    def run(
        self,
        x0: np.ndarray,
        reference: BatchRefGrid,
        step: float,
        n_steps: int,
        *,
        fpar: np.ndarray | None = None,
        save_every: int = 1,
    ) -> BatchResult:
        """Integrate all B runs for ``n_steps`` RK4 steps of ``step`` [s].

        Args:
            x0: initial states, shape (B, 2n + nz).
            reference: see :data:`BatchRefGrid`.
            fpar: per-run float parameters, shape (B, NF) (default: the packed ones, shared).
            save_every: keep every k-th step (times k h, k = 0, save_every, ...).

        Raises:
            SimulationDivergedError: a state or torque became non-finite (names the run).
        """
        import numba

        before = numba.get_num_threads()
        numba.set_num_threads(min(self.num_threads, numba.config.NUMBA_NUM_THREADS))
        try:
            return self._run(x0, reference, step, n_steps, fpar=fpar, save_every=save_every)
        finally:
            numba.set_num_threads(before)

    def _run(
        self,
        x0: np.ndarray,
        reference: BatchRefGrid,
        step: float,
        n_steps: int,
        *,
        fpar: np.ndarray | None = None,
        save_every: int = 1,
    ) -> BatchResult:
        p = self.packed
        n, ns, nb = p.n, p.ns, self.batch
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (nb, ns):
            raise DimensionError("x0", (nb, ns), x0.shape)
        fp = p.fpar[None, :] if fpar is None else np.ascontiguousarray(fpar, dtype=float)
        if fp.ndim != 2 or fp.shape[1] != p.fpar.size or fp.shape[0] not in (1, nb):
            raise DimensionError("fpar", f"(1 or {nb}, {p.fpar.size})", fp.shape)
        fp = np.ascontiguousarray(fp)
        self.X[:] = x0
        h = float(step)
        n_save = n_steps // save_every + 1
        xs = np.zeros((nb, n_save, ns))
        us = np.zeros((nb, n_save, n))
        st = K.batch_stage
        wb = self.WB
        bufs = (p.ipar, self.Q, self.V, self.T, self.U)
        chunk = save_every * max(1, CHUNK // save_every)
        done = 0
        started = False
        while done < n_steps:
            m = min(chunk, n_steps - done)
            ref = np.asarray(reference(step_grid(done, m, h)), dtype=float)
            if ref.ndim == 2:
                ref = ref[None]
            ref = np.ascontiguousarray(ref)
            if ref.shape[1:] != (3 * m + 1, 3 * n) or ref.shape[0] not in (1, nb):
                raise DimensionError(
                    "reference(t)", f"(1 or {nb}, {3 * m + 1}, {3 * n})", ref.shape
                )
            if not started:
                st(-1, h, 0, self.A, wb, ref, fp, *bufs)
                xs[:, 0] = self.X
                us[:, 0] = self.U
                started = True
            if self.cm is not None:
                self._compiled_chunk(m, done, h, ref, fp, xs, us, save_every)
                done += m
                continue
            for kk in range(m):
                self.plant()
                st(0, h, 3 * kk + 1, self.A, wb, ref, fp, *bufs)
                self.plant()
                st(1, h, 3 * kk + 1, self.A, wb, ref, fp, *bufs)
                self.plant()
                st(2, h, 3 * kk + 2, self.A, wb, ref, fp, *bufs)
                self.plant()
                st(3, h, 3 * kk + 3, self.A, wb, ref, fp, *bufs)
                k = done + kk + 1
                if k % save_every == 0:
                    xs[:, k // save_every] = self.X
                    us[:, k // save_every] = self.U
            b, e = K.batch_first_bad(wb, ns)
            if b >= 0:
                raise SimulationDivergedError(
                    f"run {b}: non-finite value (state entry {e})",
                    time=(done + m) * h,
                    joint=f"run {b}",
                    quantity="x",
                )
            done += m
        t = np.arange(n_save) * save_every * h
        return BatchResult(t=t, x=xs, u=us, steps=n_steps)

    def _compiled_chunk(self, m, done, h, ref, fp, xs, us, every) -> None:
        cm = self.cm
        status = np.zeros(self.batch, dtype=np.int64)
        run_batch_chunk(
            m,
            done,
            h,
            self.WB,
            fp,
            self.packed.ipar,
            ref,
            xs,
            us,
            every,
            cm.parent,
            cm.kind,
            cm.fm,
            cm.gravity,
            self.WK,
            self.ACC,
            status,
        )
        bad = np.flatnonzero(status)
        if bad.size:
            b = int(bad[0])
            raise SimulationDivergedError(
                f"run {b}: non-finite state",
                time=int(status[b]) * h,
                joint=f"run {b}",
                quantity="x",
            )
