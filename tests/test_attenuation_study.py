"""The attenuation study as suites of the benchmark engine: a stored cell's L2 gain is the
gain of the run the study made before it was a suite, bit for bit.

The oracle is written out here: the paper case, the controller with rho, the settings of
:func:`modarm.hinf.run.check_config` (RK4 at 5e-5 s / k, a record every k steps, the
state every 10 k), the run and :func:`modarm.hinf.hinf_check` on the AVERAGE split. The
engine's cell (its step and record from the suite's options, the gain computed on the
worker by the ``l2_gain`` measure) must give the same floats: gain, both norms, eq. (44)
holding, the fraction inside the residual set, and max |e| per joint after settling.
"""

from __future__ import annotations

from modarm.benchmark.cells import run_identity
from modarm.benchmark.prepare import prepare_suite
from modarm.control import ControllerParams
from modarm.decomposition import Decomposition, LocalSplit
from modarm.hinf import hinf_check
from modarm.hinf.run import check_config
from modarm.sim.experiments import COMPARISON, build_controller, paper_case, run_case
from modarm.studies.attenuation import attenuation_suite, run_study

DURATION = 0.5
RHOS = (0.02, 0.05)  # k = 7 and k = 1 record steps


def test_stored_gains_equal_the_check_config_runs(tmp_path):
    points = run_study(("paper_b",), RHOS, DURATION, tmp_path / "a.sqlite", workers=1)
    assert [(p.config, p.rho, p.status) for p in points] == [("paper_b", r, "ok") for r in RHOS]
    case = paper_case("paper_b")
    for p in points:
        params = ControllerParams(rho=p.rho)
        cfg = check_config(params, DURATION)
        ctrl = build_controller(COMPARISON[0], case, params)
        res, err = run_case(case, COMPARISON[0], cfg, params, controller=ctrl)
        assert err is None and p.step == cfg.step and p.r == params.r
        dec = Decomposition.from_plant(case.robot.plant, LocalSplit.AVERAGE)
        windows = hinf_check(res, ctrl, [dec]).split(LocalSplit.AVERAGE).windows
        assert len(p.windows) == len(windows) >= 1
        for a, b in zip(p.windows, windows, strict=True):
            assert (a.t0, a.t_end, a.e_norm, a.w_norm, a.gain) == (
                b.t0,
                b.t_end,
                b.e_norm,
                b.w_norm,
                b.gain,
            )
            assert (a.holds, a.inside_residual_set) == (b.holds, b.inside_residual_set)
        assert p.max_abs_e == tuple(res.metrics()["max_abs_e"])
    # run again on the same store: read, not run (the same points)
    again = run_study(("paper_b",), RHOS, DURATION, tmp_path / "a.sqlite", workers=1)
    assert again == points


def test_a_measure_is_in_the_key_only_when_named():
    """Cells of a suite without measures keep the keys they had (the identity is the run's
    options and nothing else); naming a measure makes other cells."""
    import dataclasses

    suite = attenuation_suite(("paper_b",), 0.05, DURATION)
    (with_gain,) = prepare_suite(suite).cells
    (plain,) = prepare_suite(dataclasses.replace(suite, measures=())).cells
    assert with_gain.options == plain.options and with_gain.key != plain.key
    assert '"measures":["l2_gain"]' in with_gain.identity
    assert "measures" not in plain.identity and "measures" not in run_identity(plain.options)
