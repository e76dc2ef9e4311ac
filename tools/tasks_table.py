"""The real-task table of issue 21 (README and the tasks note): a 2 kg payload picked up at
5 s, and a task-space circle on a 6-joint arm.

Usage::

    python tools/tasks_table.py [--out results/tasks] [--duration 10] [--only payload,circle]

Payload: the paper's controller, PD and computed torque (fair gains) on paper_a (the
paper's reference and q(0)), an IMPROV arm (improv_6dof) and a HEBI kit (A-2085-06) (their
default reference and start), 2 kg fixed to the tool frame at t = 5 s (point mass), the
controller not told; per run: max |e| (over the joints) in [4, 5) s and in (5, T] s, and
the recovery time: the first time after 5 s from which max_i |e_i| stays within 10 % above
its largest value over [4, 5) s (">" the rest of the run if it does not), and max |e| over
the last second. A payload above the arm's
rating (:func:`modarm.tasks.events.payload_rating`) is refused by name and run again with
the overload allowed (warned), marked in the table.

Circle: arm6_anthropomorphic from q = (0, 0.5, 1.0, 0.3, 0.7, 0.2), a circle of radius
0.1 m in the horizontal plane through the tool, pose held, one turn rest to rest in 8 s,
waypoints every 20 ms solved by IK (pink); per controller: the IK's residual, max |e| of
the joints and the closed loop's end-effector error (max over the run and at the
waypoints).

Prints a Markdown table and writes ``OUT/tasks_table.json`` and ``OUT/tasks_table.md``
(atomically), and for each payload run the error figure with the event marker.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from modarm.assembly.robot import load_robot  # noqa: E402
from modarm.control import ControllerKind, GainSet  # noqa: E402
from modarm.errors import ModarmError  # noqa: E402
from modarm.sim import SimulationConfig, simulate  # noqa: E402
from modarm.sim.experiments import (  # noqa: E402
    ControllerChoice,
    default_case,
    make_controller,
    paper_case,
)
from modarm.tasks.events import PayloadEvent, PayloadOverload, payload_rating  # noqa: E402
from modarm.util.atomic import write_atomic  # noqa: E402
from modarm.util.paths import ASSEMBLIES_DIR  # noqa: E402

CHOICES = (
    ControllerChoice(ControllerKind.FUZZY),
    ControllerChoice(ControllerKind.PD, GainSet.FAIR),
    ControllerChoice(ControllerKind.CT, GainSet.FAIR),
)
ROBOTS = ("paper_a", "improv_6dof", "hebi_A-2085-06")
T_EVENT, MASS = 5.0, 2.0
Q_CIRCLE = (0.0, 0.5, 1.0, 0.3, 0.7, 0.2)
RECOVERY_BAND = 1.1
"""Recovered: max_i |e_i| back within this factor of its largest value over [4, 5) s."""


def _case(name: str):
    if name.startswith("paper_"):
        return paper_case(name)
    return default_case(load_robot(ASSEMBLIES_DIR / f"{name}.yaml"))


def _config(plant, ctrl, duration: float) -> SimulationConfig:
    """The run's settings with the step and integrator of ``modarm simulate``'s planner."""
    from modarm.sim.step_plan import plan_actuated

    plan = plan_actuated(plant, ctrl, None, duration)
    return SimulationConfig(
        duration=duration, step=plan.step, integrator=plan.integrator, progress=False
    )


def _recovery(t: np.ndarray, emax: np.ndarray, band: float, t_event: float) -> float | None:
    """First time after t_event from which emax stays <= band (None: not within the run)."""
    after = t > t_event
    above = np.flatnonzero(after & (emax > band))
    if above.size == 0:
        return 0.0
    last = above[-1]
    return None if last + 1 >= t.size else float(t[last + 1] - t_event)


def payload_row(name: str, choice: ControllerChoice, duration: float, out: Path) -> dict:
    case = _case(name)
    robot = case.robot
    row = {"robot": name, "controller": choice.label, "mass_kg": MASS, "t_event_s": T_EVENT}
    rating = payload_rating(robot.plant, robot.tool_frame)
    row["rating_kg"] = rating["rating_kg"]
    ctrl = make_controller(choice, case.reference, robot.plant)
    cfg = _config(robot.plant, ctrl, duration)
    row["step_s"] = cfg.step
    events = [PayloadEvent(T_EVENT, MASS)]
    overload = rating["rating_kg"] < MASS
    if overload:
        row["refused"] = f"above the rating {rating['rating_kg']:.3g} kg (joint {rating['joint']})"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PayloadOverload)
            res = simulate(
                robot.plant,
                ctrl,
                case.q0,
                case.qd0,
                cfg,
                robot=robot,
                events=events,
                allow_overload=overload,
            )
    except ModarmError as err:
        row["error"] = str(err)
        return row
    emax = np.abs(res.e).max(axis=1)
    before = (res.t >= T_EVENT - 1.0) & (res.t < T_EVENT)
    after = res.t > T_EVENT
    row["max_e_before_rad"] = float(emax[before].max())
    row["max_e_after_rad"] = float(emax[after].max())
    row["max_e_last_s_rad"] = float(emax[res.t >= duration - 1.0].max())
    row["recovery_s"] = _recovery(res.t, emax, RECOVERY_BAND * row["max_e_before_rad"], T_EVENT)
    from modarm.results.plots import plot_error

    plot_error(res, out / f"payload_{name}_{choice.label}.png", f"{name}, {choice.label}")
    return row


def circle_rows(duration: float) -> list[dict]:
    from modarm.tasks import paths
    from modarm.tasks.ik import end_effector_error, frame_placements, solve_path

    robot = load_robot(ASSEMBLIES_DIR / "arm6_anthropomorphic.yaml")
    q0 = np.array(Q_CIRCLE)
    p0, r0 = frame_placements(robot.model, robot.tool_frame, q0[None])
    path = paths.circle(p0[0], 0.1, duration, rotation=r0[0], frame=robot.tool_frame)
    sol = solve_path(robot.model, path, q0)
    rows = []
    for choice in CHOICES:
        ctrl = make_controller(choice, sol.reference, robot.plant)
        cfg = _config(robot.plant, ctrl, duration)
        res = simulate(robot.plant, ctrl, q0, None, cfg, robot=robot)
        ee = end_effector_error(robot.model, sol, res.t, res.q)
        rows.append(
            {
                "robot": "arm6_anthropomorphic",
                "controller": choice.label,
                "waypoints": len(path.waypoints),
                "ik_max_position_error_m": float(sol.position_error.max()),
                "max_abs_e_rad": float(np.max(ee["joint_max_abs_e_rad"])),
                "ee_max_m": ee["max_m"],
                "ee_at_waypoints_max_m": ee["at_waypoints_max_m"],
            }
        )
    return rows


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def markdown(payload: list[dict], circle: list[dict], duration: float) -> str:
    lines = []
    if payload:
        lines += [
            f"2 kg payload at the tool frame at t = 5 s ({duration:g} s runs, fair gains for "
            "the baselines); max over the joints of |e| [rad]:",
            "",
            "| robot | controller | rating [kg] | max\\|e\\| [4, 5) s | max\\|e\\| (5, "
            f"{duration:g}] s | max\\|e\\| last second | recovery [s] | note |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in payload:
            rec = r.get("recovery_s")
            rec_txt = _fmt(rec) if "error" not in r else "-"
            if "error" not in r and rec is None:
                rec_txt = f"> {duration - T_EVENT:g}"
            note = r.get("error") or ("overload allowed: " + r["refused"] if "refused" in r else "")
            lines.append(
                f"| {r['robot']} | {r['controller']} | {_fmt(r['rating_kg'])} | "
                f"{_fmt(r.get('max_e_before_rad'))} | {_fmt(r.get('max_e_after_rad'))} | "
                f"{_fmt(r.get('max_e_last_s_rad'))} | {rec_txt} | {note} |"
            )
    if circle:
        c0 = circle[0]
        lines += [
            "",
            f"Task-space circle (r = 0.1 m, pose held, {c0['waypoints']} waypoints, IK "
            f"residual {c0['ik_max_position_error_m']:.2g} m) on arm6_anthropomorphic:",
            "",
            "| controller | max\\|e\\| joints [rad] | end effector max [m] | at the waypoints [m] |",
            "|---|---|---|---|",
        ]
        for r in circle:
            lines.append(
                f"| {r['controller']} | {_fmt(r['max_abs_e_rad'])} | {_fmt(r['ee_max_m'])} | "
                f"{_fmt(r['ee_at_waypoints_max_m'])} |"
            )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/tasks")
    ap.add_argument("--duration", type=float, default=10.0, help="payload runs [s]")
    ap.add_argument("--circle-duration", type=float, default=8.0, help="[s]")
    ap.add_argument("--only", default="payload,circle")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    only = set(args.only.split(","))
    payload = []
    if "payload" in only:
        for name in ROBOTS:
            for choice in CHOICES:
                print(f"payload: {name}, {choice.label} ...", flush=True)
                payload.append(payload_row(name, choice, args.duration, out))
    circle = circle_rows(args.circle_duration) if "circle" in only else []
    text = markdown(payload, circle, args.duration)
    print(text)
    record = {"payload": payload, "circle": circle, "duration_s": args.duration}
    write_atomic(out / "tasks_table.json", json.dumps(record, indent=2) + "\n")
    write_atomic(out / "tasks_table.md", text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
