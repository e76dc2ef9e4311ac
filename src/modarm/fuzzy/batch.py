"""The normalised fuzzy basis xi (eq. 10-12) over a batch of points, compiled.

:meth:`modarm.fuzzy.basis.FuzzyBasis.xi_batch` calls these: one compiled loop over the
points running the kernels of :mod:`modarm.fuzzy.kernels` (the controller's own, the ones
:meth:`~modarm.fuzzy.basis.FuzzyBasis.xi` runs as plain Python), so each row equals
``basis.xi(*point)`` bit for bit (tests/test_fuzzy_batch.py) at about 1/100 of the cost:
the H-infinity check evaluates three bases per joint at every record sample of a run.
Compiled once and cached on disk (``cache=True``; ``scripts/install.sh`` compiles them
ahead, :mod:`modarm.sim.warmup`); ``nogil``, so batches can run in threads. numba checks
a cached function against its own file only, and the kernels live in another: so the
functions are closures over :data:`SOURCES_DIGEST` (the SHA-256 of both files), which
numba's cache key includes, and an edited kernel is compiled afresh, never loaded stale.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
from numba import njit

from modarm.fuzzy import kernels as K

JIT_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}
"""Compile options (the kernels' IEEE semantics as in the simulation driver)."""

SOURCES_DIGEST = hashlib.sha256(
    Path(K.__file__).read_bytes() + b"\0" + Path(__file__).read_bytes()
).hexdigest()
"""SHA-256 of modarm/fuzzy/kernels.py and of this file: part of the compiled cache key."""


def _compile(digest: str):
    """(xi_batch_1d, xi_batch_2d) as closures over ``digest`` (their cache key)."""

    @njit(**JIT_OPTIONS)
    def xi_batch_1d(st, x, out):
        """xi of a one-input system at every x[b] into out[b, :] (st: its SetTable).

        Args:
            st: :class:`~modarm.fuzzy.kernels.SetTable` (arrays).
            x: (B,) inputs.
            out: (B, m) result, written.
        """
        if len(digest) == 0:  # never: digest is the cache key (a closure cell)
            return
        m = out.shape[1]
        mu = np.zeros(m)
        for b in range(x.shape[0]):
            v = x[b]
            K.membership_grades(st, v, mu)
            K.basis_1d(st, v, mu)
            for k in range(m):
                out[b, k] = mu[k]

    @njit(**JIT_OPTIONS)
    def xi_batch_2d(fz, q, qd, out):
        """xi_f of a two-input system at every (q[b], qd[b]) into out[b, :].

        Args:
            fz: :class:`~modarm.fuzzy.kernels.FuzzyTables` (arrays; q, qd the two inputs' sets,
                rule_q, rule_qd the rules).
            q, qd: (B,) inputs.
            out: (B, R) result, written.
        """
        if len(digest) == 0:  # never: digest is the cache key (a closure cell)
            return
        sc = K.LawScratch(
            np.zeros(len(fz.q.centres)),
            np.zeros(len(fz.qd.centres)),
            np.zeros(len(fz.s.centres)),
            np.zeros(out.shape[1]),
        )
        nr = out.shape[1]
        for b in range(q.shape[0]):
            K.membership_grades(fz.q, q[b], sc.mu_q)
            K.membership_grades(fz.qd, qd[b], sc.mu_qd)
            K.basis_f(fz, q[b], qd[b], sc)
            for r in range(nr):
                out[b, r] = sc.xi_f[r]

    return xi_batch_1d, xi_batch_2d


xi_batch_1d, xi_batch_2d = _compile(SOURCES_DIGEST)
