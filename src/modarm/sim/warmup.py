"""``python -m modarm.sim.warmup``: compile the simulation core once (numba, cached on disk).

``scripts/install.sh`` runs it, so that a first ``modarm simulate`` does not sit silent
for the half minute of numba compilation.
"""

from __future__ import annotations

import time

import numpy as np


def warm_up() -> float:
    """Run 10 compiled steps of paper_a (compiling or loading the cache); returns the wall [s]."""
    from modarm.assembly.robot import load_robot
    from modarm.control import DecentralizedController
    from modarm.control.trajectories import paper_reference_a
    from modarm.sim.config import SimulationConfig
    from modarm.sim.loop import run_loop
    from modarm.util.paths import ASSEMBLIES_DIR

    t0 = time.perf_counter()
    robot = load_robot(ASSEMBLIES_DIR / "paper_a.yaml")
    ctrl = DecentralizedController(paper_reference_a())
    x0 = np.concatenate(([2.0, 2.0], [0.0, 0.0], ctrl.initial_state()))
    run_loop(robot.plant, ctrl, x0, SimulationConfig(duration=5e-4, progress=False))
    return time.perf_counter() - t0


if __name__ == "__main__":
    print(f"modarm: simulation core ready ({warm_up():.1f} s)")
