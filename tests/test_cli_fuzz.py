"""Random option values fed to ``modarm simulate``: a result or a named error, never a traceback.

Robot arguments, durations, steps, initial states, gains and output paths are drawn from valid and
invalid values alike (NaN, inf, negative, absurdly large, odd stems, unwritable
folders). Every run is tiny (at most ~100 RK4 steps), so the default suite draws a
few examples; ``-m slow`` draws many.
"""

from __future__ import annotations

import contextlib
import io
import math
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from modarm.cli import main
from modarm.results.result import SimulationResult

BAD = [math.nan, math.inf, -math.inf, 0.0, -1.0]
HUGE = [1e6, 1e300]
"""Absurd durations (1e6: the record would not fit in memory; 1e300: too many steps)."""

valid = {
    "target": st.just("paper_b"),
    "duration": st.floats(1e-3, 5e-3),
    "step": st.floats(5e-5, 2e-4),
    "q0": st.none() | st.lists(st.floats(-4.0, 4.0), min_size=2, max_size=2),
    "k": st.none() | st.lists(st.floats(0.5, 50.0), min_size=2, max_size=2),
    "rho": st.none() | st.floats(0.02, 1.0),
    "stem": st.sampled_from(["run", "run_h2.5e-3", "a b.c", "deep/er/run", "x.npz"]),
}
any_value = {
    "target": st.sampled_from(["paper_b", "nope", "missing.yaml", "dir.urdf/", "/", "example:x"]),
    "duration": st.sampled_from(BAD + HUGE) | valid["duration"],
    "step": st.sampled_from(BAD + [1e-2, 1e300]) | valid["step"],
    "q0": valid["q0"]
    | st.lists(st.sampled_from([math.nan, math.inf, 10.0, 1e300]) | st.floats(-4, 4), max_size=3),
    "k": valid["k"] | st.lists(st.sampled_from(BAD) | st.floats(0.5, 50.0), min_size=2, max_size=2),
    "rho": valid["rho"] | st.sampled_from(BAD),
    "stem": valid["stem"]
    | st.sampled_from(["", "/sys/run", ".", "..", "x/"])
    | st.text(st.characters(codec="utf-8", exclude_characters="/\x00"), min_size=1, max_size=12),
}


@st.composite
def options(draw):
    """Half the draws all valid (a run happens), half with any value in any option."""
    pool = valid if draw(st.booleans()) else any_value
    opts = {name: draw(strategy) for name, strategy in pool.items()}
    opts["controller"] = draw(st.sampled_from(["fuzzy", "pd", "ct"]))
    return opts


def _argv(target, duration, step, q0, k, rho, stem, controller, folder: Path) -> list[str]:
    out = stem if stem.startswith("/") else f"{folder}/{stem}"
    argv = ["simulate", target, "--controller", controller]
    argv += ["--duration", repr(duration), "--step", repr(step), "-o", out]
    if q0 is not None:
        argv += ["--q0", *map(repr, q0)]
    if k is not None:
        argv += ["--k", *map(repr, k)]
    if rho is not None:
        argv += ["--rho", repr(rho)]
    return argv


def _check(target, duration, step, q0, k, rho, stem, controller):
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        argv = _argv(target, duration, step, q0, k, rho, stem, controller, folder)
        err, out = io.StringIO(), io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
            try:
                rc = main(argv)
            except SystemExit as exc:  # argparse: an option it cannot parse
                rc = exc.code
        text = err.getvalue()
        event(f"exit code {rc}")
        assert "Traceback (most recent" not in text and "internal error" not in text, (argv, text)
        assert rc in (0, 1, 2), (argv, rc, text)
        written = sorted(p for p in folder.rglob("*") if p.is_file())
        if rc == 2:
            assert text.startswith(("modarm simulate: error:", "usage:")), (argv, text)
            assert written == [], (argv, written)
        else:  # a result (1: diverged, its partial result kept)
            npz = [p for p in written if p.suffix == ".npz"]
            assert len(npz) == 1 and len(written) == 2, (argv, written)
            SimulationResult.load(npz[0])
        assert not any(p.name.endswith(".tmp") for p in written)


FAST = settings(
    max_examples=20,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)


@FAST
@given(options())
def test_simulate_options_give_a_result_or_a_named_error(opts):
    _check(**opts)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(options())
def test_simulate_options_many(opts):
    _check(**opts)
