"""Up-front checks of command-line numbers: finite values, run sizes that fit in memory.

Each check raises :class:`~modarm.errors.OptionError` (or
:class:`~modarm.errors.ResourceLimitError`) naming the option and what is allowed,
before anything is computed or written.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

from modarm.errors import OptionError, ResourceLimitError

BYTES_PER_FLOAT = 8
MAX_STEPS = 2**53
"""Largest step count a float time grid can index exactly."""


def finite(option: str, value: float | None, *, positive: bool = False) -> float | None:
    """``value`` if it is a finite number (and > 0 when ``positive``); None passes."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or (positive and not v > 0.0):
        allowed = "a finite number" + (" > 0" if positive else "")
        raise OptionError(option, value, f"allowed: {allowed}")
    return v


def finite_vector(option: str, values: Sequence[float] | None, n: int) -> list[float] | None:
    """``values`` if there are exactly ``n`` of them and all are finite; None passes."""
    if values is None:
        return None
    vals = [float(v) for v in values]
    if len(vals) != n:
        raise OptionError(option, vals, f"allowed: exactly {n} finite numbers (one per joint)")
    bad = [v for v in vals if not math.isfinite(v)]
    if bad:
        raise OptionError(option, vals, f"allowed: finite numbers only ({bad[0]} is not)")
    return vals


def available_memory() -> int:
    """Memory a new allocation may use [bytes]: MemAvailable, else the physical memory."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def _gib(n_bytes: float) -> str:
    return f"{n_bytes / 2**30:.3g} GiB"


def run_size(duration: float, step: float, n: int, *, record_every: int = 1) -> tuple[int, int]:
    """(steps, bytes of the recorded arrays) of a run of ``n`` joints.

    The record holds t, q, qd, tau and the reference y, yd, ydd per recorded step:
    (1 + 6 n) floats per row, one row every ``record_every`` steps.

    Raises:
        OptionError: duration or step not finite and > 0, or a step count beyond 2^53.
    """
    finite("--duration", duration, positive=True)
    finite("--step", step, positive=True)
    steps = duration / step
    if not steps < MAX_STEPS:
        raise OptionError(
            "--duration", duration, f"allowed: at most {MAX_STEPS:.3g} steps of {step:g} s"
        )
    steps_i = max(1, int(round(steps)))
    rows = steps_i // max(1, int(record_every)) + 1
    return steps_i, rows * (1 + 6 * n) * BYTES_PER_FLOAT


def check_run_fits(
    duration: float, step: float, n: int, *, record_every: int = 1, budget: int | None = None
) -> int:
    """The step count of a run, after checking its record fits in ``budget`` bytes.

    Args:
        budget: bytes allowed (default: the available memory, :func:`available_memory`).

    Raises:
        ResourceLimitError: the record would need more memory than ``budget``.
    """
    steps, need = run_size(duration, step, n, record_every=record_every)
    budget = available_memory() if budget is None else budget
    if need > budget:
        longest = budget / need * duration
        raise ResourceLimitError(
            "--duration",
            duration,
            f"{steps:.3g} steps of {step:g} s on {n} joints need {_gib(need)} for the record, "
            f"but only {_gib(budget)} is available; allowed: a duration up to about "
            f"{longest:.3g} s at this step (or a larger --step)",
        )
    return steps
