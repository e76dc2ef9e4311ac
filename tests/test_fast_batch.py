"""B runs in lockstep (abaInParallel) reproduce B independent single runs of the fast loop."""

from __future__ import annotations

import numpy as np
import pytest

from modarm.control.decentralized import DecentralizedController
from modarm.control.params import ControllerParams
from modarm.errors import SimulationDivergedError
from modarm.fast import BatchLoop, batch_fpar, fast_loop, pack_controller
from modarm.fast.loop import PlantKind, reference_sampler
from modarm.paths import ASSEMBLIES_DIR
from modarm.robot import load_robot
from modarm.sim import SimulationConfig
from modarm.trajectories import SumOfSines, paper_reference_a


@pytest.fixture(scope="module")
def robot():
    return load_robot(ASSEMBLIES_DIR / "paper_a.yaml")


@pytest.mark.parametrize(
    ("plant_kind", "threads", "n_steps"),
    [
        (PlantKind.PINOCCHIO, 1, 2000),
        (PlantKind.PINOCCHIO, 2, 100),
        # the compiled batched kernel costs ~45 s of numba compilation on a cold cache
        pytest.param(PlantKind.COMPILED, 1, 2000, marks=pytest.mark.slow),
        pytest.param(PlantKind.COMPILED, 2, 2000, marks=pytest.mark.slow),
    ],
)
def test_batch_equals_independent_runs(robot, plant_kind, threads, n_steps):
    plant = robot.plant
    ctrl = DecentralizedController(paper_reference_a())
    pk = pack_controller(ctrl, plant)
    b = 5
    rng = np.random.default_rng(11)
    x0 = np.tile(np.concatenate(([2.0, 2.0], [0.0, 0.0], ctrl.initial_state())), (b, 1))
    x0[:, :4] += rng.normal(0.0, 0.3, (b, 4))
    gains = zip(rng.uniform(3, 5, b), rng.uniform(8, 12, b), strict=True)
    params = [ControllerParams(k=(float(k1), float(k2))) for k1, k2 in gains]
    fp = batch_fpar(params, plant.damping, plant.coulomb, pk)
    step, every = 5e-5, 10
    loop = BatchLoop(plant.model, pk, b, num_threads=threads, plant=plant_kind)
    res = loop.run(x0, reference_sampler(ctrl.reference), step, n_steps, fpar=fp, save_every=every)
    cfg = SimulationConfig(
        duration=n_steps * step,
        step=step,
        record_every=every,
        state_record_every=every,
        progress=False,
    )
    assert cfg.n_steps == n_steps
    for i in range(b):
        single = fast_loop(
            plant, DecentralizedController(paper_reference_a(), params[i]), x0[i], cfg
        )
        np.testing.assert_array_equal(res.t, single.t)
        assert np.abs(res.x[i, :, :2] - single.q).max() <= 1e-9
        assert np.abs(res.x[i, :, 2:4] - single.qd).max() <= 1e-9
        assert np.abs(res.x[i, :, 4:] - single.z).max() <= 1e-9
        assert np.abs(res.u[i] - single.tau).max() <= 1e-9 * np.abs(single.tau).max()
    # the runs differ from one another (different x0 and gains)
    assert np.abs(res.x[0, -1, :2] - res.x[1, -1, :2]).max() > 1e-6


def test_batch_with_per_run_references(robot):
    plant = robot.plant
    ctrl = DecentralizedController(paper_reference_a())
    pk = pack_controller(ctrl, plant)
    trajs = [paper_reference_a(), SumOfSines([[0.3], [-0.2]], [[1.5], [2.5]], offsets=[0.1, 0.2])]
    x0 = np.tile(np.concatenate(([0.5, 0.5], [0.0, 0.0], ctrl.initial_state())), (2, 1))

    def refs(t):
        return np.stack([reference_sampler(tr)(t) for tr in trajs])

    res = BatchLoop(plant.model, pk, 2).run(x0, refs, 5e-5, 600, save_every=600)
    cfg = SimulationConfig(
        duration=600 * 5e-5, step=5e-5, record_every=600, state_record_every=600, progress=False
    )
    for i, tr in enumerate(trajs):
        single = fast_loop(plant, DecentralizedController(tr), x0[i], cfg)
        assert np.abs(res.x[i, :, :2] - single.q).max() <= 1e-9


@pytest.mark.parametrize(
    "plant_kind",
    [PlantKind.PINOCCHIO, pytest.param(PlantKind.COMPILED, marks=pytest.mark.slow)],
)
def test_batch_divergence_names_the_run(robot, plant_kind):
    plant = robot.plant
    ctrl = DecentralizedController(paper_reference_a())
    pk = pack_controller(ctrl, plant)
    x0 = np.tile(np.concatenate(([2.0, 2.0], [0.0, 0.0], ctrl.initial_state())), (3, 1))
    x0[2, 4:] = np.nan
    with pytest.raises(SimulationDivergedError, match="run 2"):
        BatchLoop(plant.model, pk, 3, plant=plant_kind).run(
            x0, reference_sampler(ctrl.reference), 5e-5, 10
        )
