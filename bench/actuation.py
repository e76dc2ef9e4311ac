"""The actuator / sensor layer's cost on the compiled loop: each profile against the same
loop without the layer.

paper_a, the same duration and step for every run, timed interleaved (best of
``repeat``) so that all see the same load. Sampled profiles also evaluate the controller
once per control period instead of at every RK4 stage, so each is compared with the
core's own SAMPLED mode at the same period without the layer:

* ``module`` (continuous; saturation and speed-torque line at every stage) against
  ``ideal``, the paper's controller;
* ``industrial@h`` (every element of the layer, noise included, control period = the step
  h) against ``sampled@h``, the paper's controller;
* ``industrial`` (4 kHz, one-period delay) against ``sampled@4kHz``, with computed torque
  (fair gains, exact model): the paper's controller, with or without its robust
  modification, leaves its trajectory at 4 kHz within 20 s (measured: the robust one at
  6.5 s even without the layer), and a diverged run is shorter, so not a timing.

Target: <= 20 % over the reference (ratio <= 1.2). A run that diverges anyway is reported
as a result line (when, where) and its pair has no ratio. ``hebi`` (1 kHz + delay) is not
timed: at 1 kHz even the loop without the layer diverges on paper_a (the sampled loop's
linear bound is 3.8e-4 s), so it has no reference run.
"""

from __future__ import annotations

from dataclasses import replace

from bench.timing import interleaved
from modarm.actuation import get_profile
from modarm.errors import SimulationDivergedError
from modarm.sim import ControlMode, SimulationConfig, simulate

TARGET = 1.2
"""The layer's cost target: wall time <= 1.2 x the same loop without it."""


def _computed_torque(controller, plant):
    from modarm.control import ComputedTorqueController, ControllerParams, GainSet, baseline_gains

    kp, kd = baseline_gains(GainSet.FAIR, ControllerParams())
    return ComputedTorqueController(controller.reference, plant, kp, kd)


def bench_actuation(case, duration: float, step: float, repeat: int) -> dict:
    """Wall time per run and its ratio to the same-mode run without the layer.

    Returns:
        {"case", "duration_s", "step_s", "profiles": {name: {wall_s, cpu_s, us_per_step,
        reference, ratio and cpu_ratio (wall / CPU time over the reference's, best of
        ``repeat`` each; None when either run diverged), diverged (message or None)}}}.
        On a loaded shared machine the CPU ratio is the steadier of the two.
    """
    plant, ctrl = case.robot.plant, case.controller
    ct = _computed_torque(ctrl, plant)
    q0, qd0 = case.x0[: plant.n], case.x0[plant.n : 2 * plant.n]
    cont = SimulationConfig(duration=duration, step=step, progress=False)

    def sampled(period: float) -> SimulationConfig:
        return replace(cont, mode=ControlMode.SAMPLED, control_period=period)

    # name: (config, profile, controller, reference run)
    runs = {
        "ideal": (cont, None, ctrl, "ideal"),
        "module": (cont, get_profile("module"), ctrl, "ideal"),
        "sampled@h": (sampled(step), None, ctrl, "sampled@h"),
        "industrial@h": (
            cont,
            get_profile("industrial", control_period=step, q_noise=1e-5),
            ctrl,
            "sampled@h",
        ),
        "sampled@4kHz": (sampled(2.5e-4), None, ct, "sampled@4kHz"),
        "industrial": (cont, get_profile("industrial"), ct, "sampled@4kHz"),
    }

    def fn(cfg, prof, c):
        def run():
            try:
                return simulate(plant, c, q0, qd0, cfg, actuation=prof)
            except SimulationDivergedError as err:
                return err

        return run

    for cfg, prof, c, _ in runs.values():  # compile / load the cache outside the timing
        fn(replace(cfg, duration=40 * step), prof, c)()
    tm, last = interleaved({k: fn(*v[:3]) for k, v in runs.items()}, repeat)
    steps = int(round(duration / step))
    out = {"case": case.name, "duration_s": duration, "step_s": step, "profiles": {}}
    failed = {k: str(v) for k, v in last.items() if isinstance(v, SimulationDivergedError)}
    for k, t in tm.items():
        ref = runs[k][3]
        ok = k not in failed and ref not in failed
        out["profiles"][k] = {
            **t.to_dict(),
            "us_per_step": 1e6 * t.wall / steps,
            "reference": ref,
            "controller": runs[k][2].name,
            "ratio": t.wall / tm[ref].wall if ok else None,
            "cpu_ratio": t.cpu / tm[ref].cpu if ok else None,
            "diverged": failed.get(k),
        }
    return out


def lines(res: dict) -> list[str]:
    """The table rows of :func:`bench_actuation` (for ``bench.run.table``)."""
    out = [f"actuation   paper_a {res['duration_s']:g} s at h = {res['step_s']:g} s:"]
    for k, v in res["profiles"].items():
        what = f"            {k:<14} {v['controller']:<15}"
        if v["diverged"]:
            out.append(f"{what} diverged (not a timing): {v['diverged']}")
        elif v["ratio"] is None:
            out.append(f"{what} {v['wall_s']:7.3f} s  no ratio: {v['reference']} diverged")
        else:
            out.append(
                f"{what} {v['wall_s']:7.3f} s  {v['us_per_step']:6.2f} us/step  "
                f"x{v['ratio']:.3f} wall, x{v['cpu_ratio']:.3f} CPU vs {v['reference']} "
                f"(target <= {TARGET:g})"
            )
    return out
