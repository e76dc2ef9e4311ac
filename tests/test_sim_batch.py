"""A batch of runs is a stack of single runs: same arrays, same divergence reports."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from modarm.assembly.robot import load_robot
from modarm.control.decentralized import DecentralizedController
from modarm.control.params import ControllerParams
from modarm.control.trajectories import SumOfSines, paper_reference_a
from modarm.errors import DimensionError, SimulationDivergedError
from modarm.results.result import ARRAYS, SENSED_ARRAYS, SimulationResult
from modarm.sim import SimulationConfig, simulate
from modarm.sim.batch import run_batch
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
    assert not res.diverged.any() and len(res) == b
    for i in range(b):
        single = simulate(plant, ctrls[i], x0[i, :2], x0[i, 2:4], cfg, z0=x0[i, 4:])
        assert isinstance(res[i], SimulationResult)  # the single run's result type
        for name in ARRAYS + SENSED_ARRAYS:
            np.testing.assert_array_equal(getattr(res[i], name), getattr(single, name))
        assert res[i].metrics() == single.metrics()
        assert res[i].record["controller"] == single.record["controller"]
        assert res[i].record["batch_index"] == i
    q = res.stack("q")
    assert q.shape == (b, 201, 2) and np.abs(q[0, -1] - q[1, -1]).max() > 1e-6
    assert [r.q.shape for r in res] == [(201, 2)] * b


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
            simulate(plant, ctrls[i], x0[i, :2], x0[i, 2:4], cfg, z0=x0[i, 4:])
        single, batch = info.value, res.errors[i]
        assert (batch.time, batch.joint, batch.quantity, str(batch)) == (
            single.time,
            single.joint,
            single.quantity,
            str(single),
        )
        assert isinstance(res[i], SimulationResult)
        np.testing.assert_array_equal(res[i].q, single.partial.q)
        assert res[i].record["diverged"] == single.partial.record["diverged"]


def test_an_actuation_profile_passes_through_a_batch(robot):
    from modarm.actuation import get_profile

    plant = robot.plant
    ctrls = [DecentralizedController(paper_reference_a()) for _ in range(2)]
    x0 = np.stack([np.concatenate(([2.0, 2.0], [0.0, 0.0], c.initial_state())) for c in ctrls])
    cfg = SimulationConfig(duration=0.05, progress=False)
    module = get_profile("module")
    res = run_batch(plant, ctrls, x0, cfg, actuation=[module, None], num_threads=2)
    for i, prof in enumerate((module, None)):
        single = simulate(plant, ctrls[i], x0[i, :2], x0[i, 2:4], cfg, actuation=prof)
        for name in ARRAYS + SENSED_ARRAYS:
            np.testing.assert_array_equal(getattr(res[i], name), getattr(single, name))
    assert "actuation" in res[0].record and "actuation" not in res[1].record
    assert not np.array_equal(res[0].tau, res[1].tau)  # the drives change the run
    same = run_batch(plant, ctrls, x0, cfg, actuation=module)  # one profile for every run
    np.testing.assert_array_equal(same[1].tau, res[0].tau)
    with pytest.raises(DimensionError, match="actuation"):
        run_batch(plant, ctrls, x0, cfg, actuation=[module])


def test_each_run_of_a_batch_may_have_its_own_seed(robot):
    from modarm.actuation import get_profile

    plant = robot.plant
    ctrls = [DecentralizedController(paper_reference_a()) for _ in range(3)]
    x0 = np.stack([np.concatenate(([2.0, 2.0], [0.0, 0.0], c.initial_state())) for c in ctrls])
    cfg = SimulationConfig(duration=0.02, progress=False, seed=0)
    noisy = get_profile("industrial", q_noise=1e-4)
    res = run_batch(plant, ctrls, x0, cfg, actuation=noisy, seeds=[1, 2, 1], num_threads=2)
    for i, seed in enumerate((1, 2, 1)):
        single = simulate(plant, ctrls[i], x0[i, :2], x0[i, 2:4], replace(cfg, seed=seed),
                          actuation=noisy)  # fmt: skip
        np.testing.assert_array_equal(res[i].q_sensed, single.q_sensed)
        assert res[i].record["seed"] == seed
    np.testing.assert_array_equal(res[0].q_sensed, res[2].q_sensed)  # same seed, same noise
    assert not np.array_equal(res[0].q_sensed, res[1].q_sensed)
    with pytest.raises(DimensionError, match="seeds"):
        run_batch(plant, ctrls, x0, cfg, seeds=[1])
