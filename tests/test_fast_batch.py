"""A batch of runs is a stack of single runs: same arrays, same divergence reports."""

from __future__ import annotations

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.control.decentralized import DecentralizedController
from modarm.control.params import ControllerParams
from modarm.control.trajectories import SumOfSines, paper_reference_a
from modarm.errors import SimulationDivergedError
from modarm.fast.batch import run_batch
from modarm.sim import SimulationConfig
from modarm.sim.loop import run_loop
from modarm.util.paths import ASSEMBLIES_DIR


@pytest.fixture(scope="module")
def robot():
    return load_robot(ASSEMBLIES_DIR / "paper_a.yaml")


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_equals_independent_runs(robot, threads):
    plant = robot.plant
    b = 4
    rng = np.random.default_rng(11)
    gains = zip(rng.uniform(3, 5, b), rng.uniform(8, 12, b), strict=True)
    params = [ControllerParams(k=(float(k1), float(k2))) for k1, k2 in gains]
    refs = [paper_reference_a()] * 3 + [SumOfSines([[0.3], [-0.2]], [[1.5], [2.5]])]
    ctrls = [DecentralizedController(r, p) for r, p in zip(refs, params, strict=True)]
    x0 = np.stack([np.concatenate(([2.0, 2.0], [0.0, 0.0], c.initial_state())) for c in ctrls])
    x0[:, :4] += rng.normal(0.0, 0.3, (b, 4))
    cfg = SimulationConfig(duration=0.1, record_rate=2e3, progress=False)
    res = run_batch(plant, ctrls, x0, cfg, num_threads=threads)
    assert not res.diverged.any()
    for i in range(b):
        single = run_loop(plant, ctrls[i], x0[i], cfg)
        for name in ("t", "q", "qd", "tau", "t_z", "z"):
            np.testing.assert_array_equal(getattr(res.runs[i], name), getattr(single, name))
        assert res.runs[i].metrics == single.metrics
    q = res.stack("q")
    assert q.shape == (b, 201, 2) and np.abs(q[0, -1] - q[1, -1]).max() > 1e-6


def test_batch_reports_divergence_exactly_like_a_single_run(robot):
    plant = robot.plant
    ctrls = [DecentralizedController(paper_reference_a()) for _ in range(3)]
    x0 = np.stack([np.concatenate(([2.0, 2.0], [0.0, 0.0], c.initial_state())) for c in ctrls])
    x0[1, 4 + 3] = np.inf  # run 1: a non-finite adaptive parameter
    cfg = SimulationConfig(duration=0.05, max_error=3.0, progress=False)
    x0[2, :2] = paper_reference_a().evaluate(0.0)[0] + [0.2, 3.5]  # run 2: |e| bound
    res = run_batch(plant, ctrls, x0, cfg, num_threads=2)
    assert list(res.diverged) == [False, True, True]
    for i in (1, 2):
        with pytest.raises(SimulationDivergedError) as info:
            run_loop(plant, ctrls[i], x0[i], cfg)
        single, batch = info.value, res.errors[i]
        assert (batch.time, batch.joint, batch.quantity, str(batch)) == (
            single.time,
            single.joint,
            single.quantity,
            str(single),
        )
        np.testing.assert_array_equal(res.runs[i].q, single.partial.q)
