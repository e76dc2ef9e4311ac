"""Timing helpers: best-of-r wall and CPU time, measured interleaved with a reference.

The machine is shared, so every figure is the minimum over ``repeat`` runs (the
least disturbed one), and a figure and its reference (e.g. the plant floor) are
measured alternately in the same loop so that both see the same load.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Timing:
    """Best wall time [s] and best process CPU time [s] over the repeats."""

    wall: float
    cpu: float
    repeats: int

    def to_dict(self) -> dict:
        return {"wall_s": self.wall, "cpu_s": self.cpu, "repeats": self.repeats}


def timed(fn: Callable[[], object]) -> tuple[float, float, object]:
    """(wall [s], cpu [s], result) of one call."""
    c0 = time.process_time()
    w0 = time.perf_counter()
    out = fn()
    w1 = time.perf_counter()
    c1 = time.process_time()
    return w1 - w0, c1 - c0, out


def interleaved(
    fns: dict[str, Callable[[], object]], repeat: int
) -> tuple[dict[str, Timing], dict]:
    """Run every function ``repeat`` times, alternating; best wall / CPU of each.

    Returns:
        (timings by name, last result by name).
    """
    wall = {k: float("inf") for k in fns}
    cpu = {k: float("inf") for k in fns}
    last: dict = {}
    for _ in range(repeat):
        for k, fn in fns.items():
            w, c, out = timed(fn)
            wall[k] = min(wall[k], w)
            cpu[k] = min(cpu[k], c)
            last[k] = out
    return {k: Timing(wall[k], cpu[k], repeat) for k in fns}, last


def load_average() -> list[float]:
    """1, 5, 15 minute load averages (context for the figures on a shared machine)."""
    try:
        return [float(v) for v in os.getloadavg()]
    except OSError:  # pragma: no cover
        return []
