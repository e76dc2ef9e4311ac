"""The paper's controller (unmodified, the paper's parameters) on the shipped HEBI kits.

For each assembly: modarm.sim.experiments.default_case + run_case with the fuzzy
controller, 20 s, backend FAST, the default step (or ``--step``). Prints a Markdown table:
max |e_i| over t >= SETTLE s, peak |u_i| beside each joint's effort limit, or where the
run stopped as diverged.

    python tools/hebi_paper_runs.py [--step 5e-5] [--settle 5] [assemblies ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from modarm.assembly.robot import load_robot
from modarm.sim.config import DEFAULT_STEP, Backend, SimulationConfig
from modarm.sim.experiments import ControllerChoice, ControllerKind, default_case, run_case
from modarm.util.paths import ASSEMBLIES_DIR

KITS = ("hebi_A-2085-06", "hebi_A-2084-01")


def run(path: Path, step: float, settle: float, duration: float) -> str:
    robot = load_robot(path)
    case = default_case(robot)
    config = SimulationConfig(duration=duration, step=step, backend=Backend.FAST, progress=False)
    t0 = time.perf_counter()
    res, err = run_case(case, ControllerChoice(ControllerKind.FUZZY), config)
    wall = time.perf_counter() - t0
    lines = [f"### {robot.name} (step {step:g} s, {duration:g} s, wall {wall:.1f} s)", ""]
    if err is not None:
        lines.append(f"**diverged**: {err}")
        lines.append("")
    if res is None or res.t.size == 0:
        return "\n".join(lines)
    mask = res.t >= settle
    limits = robot.plant.effort_limits
    lines += [
        f"| joint | max abs(e) t >= {settle:g} s [rad] | peak abs(u) [N.m] | effort limit [N.m] |",
        "|---|---|---|---|",
    ]
    for i, name in enumerate(robot.plant.joint_names):
        e = float(np.abs(res.e[mask, i]).max()) if mask.any() else float("nan")
        u = float(np.abs(res.tau[:, i]).max())
        lines.append(f"| {name} | {e:.3g} | {u:.3g} | {limits[i]:g} |")
    lines.append(f"\nrun reached t = {res.t[-1]:.4g} s")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("assemblies", nargs="*", help="assembly files (default: the HEBI kits)")
    ap.add_argument("--step", type=float, default=DEFAULT_STEP)
    ap.add_argument("--settle", type=float, default=5.0)
    ap.add_argument("--duration", type=float, default=20.0)
    args = ap.parse_args()
    paths = [Path(a) for a in args.assemblies] or [ASSEMBLIES_DIR / f"{k}.yaml" for k in KITS]
    for p in paths:
        print(run(p, args.step, args.settle, args.duration))
        print()


if __name__ == "__main__":
    main()
