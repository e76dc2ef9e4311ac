"""The paper's controller, unmodified with the paper's parameters, on every shipped CoBRA robot.

For each ``assemblies/improv_*.yaml`` and ``assemblies/geo_*.yaml``: the default
case (:func:`modarm.sim.experiments.default_case`: the default reference, q(0)
0.1 rad off it), the decentralized adaptive fuzzy controller with
``ControllerParams()`` (no robust modification), 20 s on the compiled backend at
the default step. Prints a Markdown table: max |e| over [5, 20] s and peak |tau|
beside the joint's effort limit, per joint.

Run: ``python tools/cobra_controller_table.py [--duration 20] [--step 5e-5] [NAME ...]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from modarm.assembly.robot import load_robot
from modarm.sim import DEFAULT_STEP, Backend, SimulationConfig
from modarm.sim.experiments import COMPARISON, default_case, run_case
from modarm.util.paths import ASSEMBLIES_DIR

SETTLED = 5.0  # [s], the start of the paper's error window


def run(name: str, duration: float, step: float) -> list[str]:
    robot = load_robot(ASSEMBLIES_DIR / f"{name}.yaml")
    case = default_case(robot, name)
    config = SimulationConfig(duration=duration, step=step, backend=Backend.FAST, record_every=20)
    start = time.perf_counter()
    res, err = run_case(case, COMPARISON[0], config)
    wall = time.perf_counter() - start
    plant = robot.plant
    status = "ok" if err is None else f"diverged: {err}"
    rows = [f"| {name} | {plant.n} | {status} (t_end {res.t[-1]:.3f} s, wall {wall:.0f} s) |"]
    rows.append("")
    rows.append(
        "| joint | max abs(e) t >= 5 s [rad or m] | peak abs(tau) [N.m or N] | effort limit |"
    )
    rows.append("| --- | --- | --- | --- |")
    settled = res.t >= SETTLED
    for i, jname in enumerate(plant.joint_names):
        emax = float(np.abs(res.e[settled, i]).max()) if settled.any() else float("nan")
        peak = float(np.abs(res.tau[:, i]).max())
        limit = plant.effort_limits[i]
        flag = " **over**" if peak > limit else ""
        rows.append(f"| {jname} | {emax:.3g} | {peak:.4g}{flag} | {limit:g} |")
    rows.append("")
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*")
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--step", type=float, default=DEFAULT_STEP)
    args = parser.parse_args()
    names = args.names or sorted(
        p.stem for p in ASSEMBLIES_DIR.glob("*.yaml") if p.stem.startswith(("improv_", "geo_"))
    )
    for name in names:
        print("\n".join(run(name, args.duration, args.step)), flush=True)


if __name__ == "__main__":
    main()
