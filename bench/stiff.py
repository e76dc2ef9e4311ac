"""Item: the stability estimate at start-up and the stiff integrator's cost per step (issue 16).

* the estimate (:func:`modarm.sim.stability.estimate_stiffness`, the closed-loop Jacobian
  at SAMPLES states and the closed-form bound at DENSE states) on paper_a and UR3:
  its wall time beside one second of simulated time of the same run;
* the cost per step of ROS2 (:mod:`modarm.sim.stiff`) beside RK4 on paper_a, UR3 and
  xArm7 at the same step (interleaved, best of ``repeat``; CPU time per step and ratio).
"""

from __future__ import annotations

from bench.timing import interleaved


def _case(name: str):
    from modarm.assembly.example_robots import load_example_robot
    from modarm.sim.experiments import default_case, paper_case

    if name.startswith("paper"):
        return paper_case(name)
    return default_case(load_example_robot(name))


def bench_stiff(quick: bool, repeat: int) -> dict:
    """Timings of the estimate and of ROS2 against RK4 (see the module docstring)."""
    from modarm.sim import simulate
    from modarm.sim.config import Integrator, SimulationConfig
    from modarm.sim.experiments import ControllerChoice, ControllerKind, build_controller
    from modarm.sim.stability import estimate_stiffness

    duration = 0.05 if quick else 0.5
    h = 1e-5
    out: dict = {"step": h, "duration": duration, "robots": {}}
    for name in ("paper_a", "ur3", "xarm7"):
        case = _case(name)
        ctrl = build_controller(ControllerChoice(ControllerKind.FUZZY), case)
        plant = case.robot.plant

        def run(integ, ctrl=ctrl, case=case, plant=plant):
            cfg = SimulationConfig(
                duration=duration, step=h, integrator=Integrator(integ), progress=False
            )
            return simulate(plant, ctrl, case.q0, case.qd0, cfg)

        run("rk4")
        run("stiff")  # compile both first
        t, _ = interleaved(
            {
                "estimate": lambda ctrl=ctrl, plant=plant: estimate_stiffness(plant, ctrl, 10.0),
                "rk4": lambda: run("rk4"),
                "stiff": lambda: run("stiff"),
            },
            repeat,
        )
        steps = duration / h
        out["robots"][name] = {
            "n": plant.n,
            "estimate_wall_s": t["estimate"].wall,
            "rk4_us_per_step": t["rk4"].cpu / steps * 1e6,
            "stiff_us_per_step": t["stiff"].cpu / steps * 1e6,
            "stiff_over_rk4": t["stiff"].cpu / t["rk4"].cpu,
            "estimate_over_1s_rk4": t["estimate"].wall / (t["rk4"].wall / duration),
        }
    return out


def table_lines(r: dict) -> list[str]:
    """The item's rows for the printed table."""
    lines = [f"== stiff integrator (ROS2) vs RK4 at h = {r['step']:g} s; stability estimate =="]
    for name, row in r["robots"].items():
        lines.append(
            f"    {name:8s} n={row['n']}: estimate {row['estimate_wall_s']:.3f} s "
            f"({row['estimate_over_1s_rk4']:.2f} x 1 s of RK4 run); RK4 "
            f"{row['rk4_us_per_step']:.2f} us/step, ROS2 {row['stiff_us_per_step']:.2f} us/step "
            f"(x {row['stiff_over_rk4']:.2f})"
        )
    return lines
