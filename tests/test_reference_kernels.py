"""The closed-form references as kernels (:mod:`modarm.control.trajectories`), plain and compiled.

The sum of sines and the quintic are evaluated by one scalar kernel each, in Python
(``evaluate``, ``sample``) and inside the compiled driver. Checked against independent
numpy transcriptions of the formulas, and a run whose reference the driver computes
against the same run with the reference sampled in Python per chunk. No timing here.
"""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.control import DecentralizedController
from modarm.control.trajectories import (
    REF_GIVEN,
    QuinticPointToPoint,
    SumOfSines,
    Trajectory,
    paper_reference_a,
)
from modarm.sim import Backend, SimulationConfig
from modarm.sim.driver import fill_reference
from modarm.sim.loop import reference_sampler, run_loop, step_grid
from modarm.util.paths import ASSEMBLIES_DIR

RNG = np.random.default_rng(7)
SINES = SumOfSines(
    RNG.normal(size=(3, 4)),
    RNG.uniform(0.5, 5.0, (3, 4)),
    RNG.normal(size=(3, 4)),
    [0.1, -0.2, 0.3],
)
QUINTIC = QuinticPointToPoint([0.0, 1.0, -0.3], [1.0, -0.5, 0.2], 2.0)


def _sines_numpy(tr: SumOfSines, t: np.ndarray):
    """y = o + sum a sin(w t + phi) and its derivatives, written out in numpy."""
    arg = tr.omegas[None] * t[:, None, None] + tr.phases[None]
    a, w = tr.amplitudes[None], tr.omegas[None]
    y = tr.offsets + (a * np.sin(arg)).sum(axis=2)
    return y, (a * w * np.cos(arg)).sum(axis=2), -(a * w * w * np.sin(arg)).sum(axis=2)


def _quintic_numpy(tr: QuinticPointToPoint, t: np.ndarray):
    u = np.clip(t / tr.duration, 0.0, 1.0)[:, None]
    d = (tr.q_end - tr.q_start)[None]
    inside = ((t > 0.0) & (t < tr.duration))[:, None]
    big_t = tr.duration
    y = tr.q_start + d * (10 * u**3 - 15 * u**4 + 6 * u**5)
    yd = np.where(inside, d * (30 * u**2 - 60 * u**3 + 30 * u**4) / big_t, 0.0)
    ydd = np.where(inside, d * (60 * u - 180 * u**2 + 120 * u**3) / big_t**2, 0.0)
    return y, yd, ydd


@pytest.mark.parametrize(("tr", "oracle"), [(SINES, _sines_numpy), (QUINTIC, _quintic_numpy)])
def test_kernels_equal_the_formulas(tr, oracle):
    t = np.concatenate(([-0.5, 0.0, 2.0, 3.0], RNG.uniform(-1.0, 25.0, 60)))
    for got, want in zip(tr.sample(t), oracle(tr, t), strict=True):
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
    y, yd, ydd = tr.evaluate(t[7])
    np.testing.assert_array_equal(
        np.concatenate((y, yd, ydd)), np.concatenate([v[7] for v in tr.sample(t)])
    )


@pytest.mark.parametrize("tr", [SINES, QUINTIC])
def test_compiled_fill_equals_the_plain_kernel_on_the_step_grid(tr):
    """The driver's rows (compiled) equal the plain kernel at the times of step_grid."""
    from numba import njit

    fill = njit(error_model="numpy", _nrt=False)(fill_reference)
    k0, m, h = 123, 50, 1e-3
    R = np.zeros((3 * m + 1, 3 * tr.n))
    fill(tr.table(), k0, m, h, R)
    rows = np.concatenate(tr.sample(step_grid(k0, m, h)), axis=1)
    np.testing.assert_array_equal(R, rows)
    R2 = [[0.0] * (3 * tr.n) for _ in range(3 * m + 1)]
    fill_reference(tr.table(lists=True), k0, m, h, R2)
    np.testing.assert_array_equal(np.array(R2), rows)


class _Sampled(Trajectory):
    """The same reference without a kernel table: sampled in Python per chunk."""

    def __init__(self, inner):
        self.inner = inner

    @property
    def n(self):
        return self.inner.n

    def evaluate(self, t):
        return self.inner.evaluate(t)

    def sample(self, t):
        return self.inner.sample(t)

    def to_dict(self):
        return self.inner.to_dict()


@pytest.mark.parametrize("backend", [Backend.FAST, Backend.REFERENCE])
def test_reference_in_the_driver_equals_the_sampled_reference(backend):
    robot = load_robot(ASSEMBLIES_DIR / "paper_a.yaml")
    ref = paper_reference_a()
    assert callable(reference_sampler(_Sampled(ref)))
    assert reference_sampler(ref).kind != REF_GIVEN
    cfg = SimulationConfig(duration=0.05, record_rate=None, progress=False, backend=backend)
    outs = []
    for tr in (ref, _Sampled(ref)):
        ctrl = DecentralizedController(tr)
        x0 = np.concatenate(([2.0, 2.0], [0.0, 0.0], ctrl.initial_state()))
        outs.append(run_loop(robot.plant, ctrl, x0, cfg))
    np.testing.assert_array_equal(outs[0].q, outs[1].q)
    np.testing.assert_array_equal(outs[0].z, outs[1].z)
