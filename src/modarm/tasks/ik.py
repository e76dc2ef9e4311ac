"""A task-space path -> a joint reference, by inverse kinematics (pink, on Pinocchio).

For each waypoint k in turn, from the previous solution (the first from ``q_start``),
the differential IK of `pink <https://github.com/stephane-caron/pink>`_ is iterated to
convergence: each iteration solves the QP

    min_dq  || J(q) dq - e(q) ||^2_W + damping || dq ||^2
    s.t.    q_min - q <= dq / g <= q_max - q      (pink's ConfigurationLimit, gain g)

for the frame task (position, and orientation when the waypoint has one; e in the
world-aligned frame, pink's ``FrameTask``) and steps q <- q + dq; the damping acts on the
step, not on q, so a converged solution has zero task error. Checked and refused by name
(:class:`~modarm.errors.TaskSpaceError`, with the waypoint and the joint):

* **reach**: a waypoint farther from the first joint than the chain's length (the sum of
  the distances between consecutive joint origins and the frame, prismatic ranges
  added) is refused before any iteration;
* **joint limits**: a waypoint the IK does not reach while a joint sits at a position
  limit names that joint; the interpolated joint reference is then checked against the
  position and velocity limits (:func:`modarm.tasks.limits.first_violation`);
* **singularity**: at each solution the task Jacobian (position rows scaled by
  1 / chain length, so every row is dimensionless) must keep sigma_min / sigma_max
  >= ``singular_tolerance``; a waypoint the IK stalls on with the ratio below
  ``stall_singular_tolerance`` is refused as a singularity too;
* anything else not reached after ``max_iterations`` is refused with its residual.

The joint samples become a :class:`~modarm.control.spline.SplineReference` (C2 cubic by
default): the reference the controller tracks. :func:`end_effector_error` measures the
closed loop's end-effector error against the path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from modarm.control.spline import Interpolation, SplineReference
from modarm.errors import TaskSpaceError
from modarm.tasks.limits import first_violation
from modarm.tasks.paths import TaskPath


@dataclass(frozen=True)
class IKOptions:
    """Settings of :func:`solve_path`.

    Attributes:
        position_tolerance: converged when |p - p_k| <= this [m].
        orientation_tolerance: and |log3(R^T R_k)| <= this [rad] (oriented paths).
        max_iterations: per waypoint.
        singular_tolerance: least sigma_min / sigma_max of the scaled task Jacobian at a
            solution.
        stall_singular_tolerance: a waypoint not reached with sigma_min / sigma_max below
            this at the last iterate (and no joint at a limit) is refused as a singularity.
        damping: Tikhonov weight on the step dq [cost^2 / rad] (pink's ``damping``).
        limit_gain: pink's ``config_limit_gain`` in (0, 1].
        solver: the QP solver (qpsolvers name; daqp is installed with modarm).
        interpolation: how the joint samples are interpolated.
    """

    position_tolerance: float = 1e-7
    orientation_tolerance: float = 1e-7
    max_iterations: int = 200
    singular_tolerance: float = 1e-3
    stall_singular_tolerance: float = 2e-2
    damping: float = 1e-8
    limit_gain: float = 0.5
    solver: str = "daqp"
    interpolation: Interpolation = Interpolation.CUBIC


@dataclass(frozen=True, eq=False)
class IKSolution:
    """The joint reference of a path, and how well the IK met each waypoint.

    Attributes:
        path: the task path. frame: the frame that follows it.
        q: joint samples at the waypoint times, (K, n).
        position_error: |p(q_k) - p_k| [m], (K,).
        orientation_error: |log3(R(q_k)^T R_k)| [rad], (K,) (zeros for a free orientation).
        iterations: per waypoint, (K,).
        conditioning: sigma_min / sigma_max of the scaled task Jacobian at q_k, (K,).
        reach: the chain length [m] used for the reach check and the scaling.
        reference: the interpolated joint reference.
    """

    path: TaskPath
    frame: str
    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    iterations: np.ndarray
    conditioning: np.ndarray
    reach: float
    reference: SplineReference

    def to_dict(self) -> dict:
        """The record's ``task_space.ik`` entry."""
        return {
            "solver": "pink differential IK (QP, configuration limits), iterated per waypoint",
            "frame": self.frame,
            "path": self.path.to_dict(),
            "max_position_error_m": float(self.position_error.max()),
            "max_orientation_error_rad": float(self.orientation_error.max()),
            "max_iterations_used": int(self.iterations.max()),
            "min_conditioning": float(self.conditioning.min()),
            "reach_m": self.reach,
        }


def _frame_id(model: pin.Model, frame: str) -> int:
    if not model.existFrame(frame):
        names = ", ".join(f.name for f in model.frames)
        raise TaskSpaceError(f"no frame '{frame}' in the model; frames: {names}")
    return model.getFrameId(frame)


def chain_length(model: pin.Model, frame_id: int, q: np.ndarray) -> tuple[float, np.ndarray]:
    """(L, o): an upper bound L [m] on the distance from the first joint's origin o (3,)
    to the frame: the distances between consecutive joint origins on the frame's chain and
    from the last to the frame (constant for revolute joints), plus the finite range of each
    prismatic joint (inf when a prismatic joint has none)."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    chain = []
    j = model.frames[frame_id].parentJoint
    while j > 0:
        chain.append(j)
        j = model.parents[j]
    chain.reverse()
    pts = [data.oMi[j].translation for j in chain] + [data.oMf[frame_id].translation]
    length = float(sum(np.linalg.norm(b - a) for a, b in zip(pts[:-1], pts[1:], strict=True)))
    for j in chain:
        kind = model.joints[j].shortname()
        if kind.startswith("JointModelP") and not kind.startswith("JointModelPlanar"):
            iq = model.joints[j].idx_q
            rng = model.upperPositionLimit[iq] - model.lowerPositionLimit[iq]
            length += float(rng) if math.isfinite(rng) and rng > 0 else math.inf
    origin = pts[0] if chain else data.oMf[frame_id].translation
    return length, np.array(origin)


def _errors(data, frame_id: int, p: np.ndarray, rot: np.ndarray | None) -> tuple[float, float]:
    m = data.oMf[frame_id]
    ep = float(np.linalg.norm(p - m.translation))
    er = 0.0 if rot is None else float(np.linalg.norm(pin.log3(m.rotation.T @ rot)))
    return ep, er


def _conditioning(model, data, frame_id, q, oriented: bool, scale: float) -> float:
    jac = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
    rows = np.vstack((jac[:3] / scale, jac[3:])) if oriented else jac[:3] / scale
    sv = np.linalg.svd(rows, compute_uv=False)
    k = min(rows.shape)
    return float(sv[k - 1] / sv[0]) if sv[0] > 0 else 0.0


def _at_limit(model: pin.Model, q: np.ndarray, names: list[str]) -> str | None:
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    for j in range(model.nq):
        if not (hi[j] > lo[j] + 1e-10 and hi[j] < 1e20):
            continue  # no limit given
        span = hi[j] - lo[j]
        if q[j] - lo[j] < 1e-4 * span or hi[j] - q[j] < 1e-4 * span:
            return names[j]
    return None


def solve_path(
    model: pin.Model,
    path: TaskPath,
    q_start: object,
    *,
    frame: str | None = None,
    joint_names: list[str] | None = None,
    velocity_limits: np.ndarray | None = None,
    options: IKOptions | None = None,
) -> IKSolution:
    """The joint reference of ``path`` (see the module docstring).

    Args:
        model: the robot's Pinocchio model (fixed base, nq == nv).
        path: the waypoints. q_start: the configuration the IK starts from (n,) [rad].
        frame: the frame (default ``path.frame``; one of them is needed).
        joint_names: for messages (default the model's).
        velocity_limits: (n,) [rad/s], inf where none (default from the model).
        options: :class:`IKOptions`.

    Raises:
        TaskSpaceError: an unknown frame, a waypoint out of reach, a joint limit, a
            singularity, a waypoint not reached, or a joint reference that breaks a
            position or velocity limit between waypoints (each with the waypoint and joint).
    """
    opt = options or IKOptions()
    name = frame or path.frame
    if name is None:
        raise TaskSpaceError("the path names no frame; give the end-effector frame")
    fid = _frame_id(model, name)
    names = joint_names or [model.names[j] for j in range(1, model.njoints)]
    q = np.array(q_start, dtype=float).reshape(-1)
    if q.shape != (model.nq,):
        raise TaskSpaceError(f"q_start has {q.size} values for {model.nq} joints")
    reach, origin = chain_length(model, fid, q)
    _check_reach(path, reach, origin, names)
    lo, hi = _position_limits(model)
    outside = np.flatnonzero((q < lo) | (q > hi))
    if outside.size:
        j = int(outside[0])
        raise TaskSpaceError(
            f"q_start = {q[j]:.6g} is outside the joint's limits [{lo[j]:g}, {hi[j]:g}]",
            joint=names[j],
        )
    qs, ep, er, its, cond = _solve_waypoints(model, fid, name, path, q, reach, names, opt)
    ref = SplineReference(
        path.times,
        qs,
        opt.interpolation,
        label=f"task_{path.label}",
        source={"task_path": path.to_dict(), "frame": name},
    )
    vel = velocity_limits
    if vel is None:
        vel = np.where(model.velocityLimit > 0, model.velocityLimit, np.inf)
    _check_reference(ref, path, lo, hi, vel, names)
    return IKSolution(path, name, qs, ep, er, its, cond, reach, ref)


def _solve_waypoints(
    model: pin.Model,
    fid: int,
    name: str,
    path: TaskPath,
    q: np.ndarray,
    reach: float,
    names: list[str],
    opt: IKOptions,
) -> tuple[np.ndarray, ...]:
    """The IK from ``q`` through every waypoint of ``path`` for frame ``name``: q (K, n),
    the position [m] and orientation [rad] errors, iterations and conditioning, each (K,).

    Raises:
        TaskSpaceError: a waypoint not reached (:func:`_not_reached`), or reached at a
            conditioning below ``opt.singular_tolerance``.
    """
    import pink
    from pink.limits import ConfigurationLimit
    from pink.tasks import FrameTask

    data = model.createData()
    task = FrameTask(name, position_cost=1.0, orientation_cost=1.0 if path.oriented else 0.0)
    limits = [ConfigurationLimit(model, config_limit_gain=opt.limit_gain)]
    K = len(path.waypoints)
    qs = np.empty((K, model.nq))
    ep = np.empty(K)
    er = np.empty(K)
    its = np.zeros(K, dtype=np.int64)
    cond = np.empty(K)
    config = pink.Configuration(model, data, q)
    for k, w in enumerate(path.waypoints):
        e_p, e_r, it = _converge(config, model, data, fid, task, limits, w, opt)
        if e_p > opt.position_tolerance or e_r > opt.orientation_tolerance:
            raise _not_reached(model, data, fid, config.q, path, reach, names, opt, k, e_p, e_r, it)
        c = _conditioning(model, data, fid, config.q, path.oriented, reach)
        if c < opt.singular_tolerance:
            raise TaskSpaceError(
                f"singular configuration: the task Jacobian's sigma_min / sigma_max = {c:.3g} "
                f"< {opt.singular_tolerance:g} (the path runs through a singularity)",
                waypoint=k,
                time=w.time,
            )
        qs[k], ep[k], er[k], its[k], cond[k] = config.q, e_p, e_r, it, c
    return qs, ep, er, its, cond


def _position_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) position limits (n,) [rad or m]: the model's, -inf / inf for a joint
    without limits (equal bounds or an upper bound of 1e20 or more)."""
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    limited = (hi > lo + 1e-10) & (hi < 1e20)
    return np.where(limited, lo, -np.inf), np.where(limited, hi, np.inf)


def _check_reach(path: TaskPath, reach: float, origin: np.ndarray, names: list[str]) -> None:
    """Every waypoint lies within ``reach`` [m] of the first joint at ``origin`` (3,).

    Raises:
        TaskSpaceError: the first one that does not, by waypoint.
    """
    for k, w in enumerate(path.waypoints):
        dist = float(np.linalg.norm(w.position - origin))
        if dist > reach * (1.0 + 1e-9):
            raise TaskSpaceError(
                f"out of reach: {dist:.4g} m from the first joint ({names[0]}), the arm "
                f"reaches at most {reach:.4g} m",
                waypoint=k,
                time=w.time,
            )


def _converge(config, model: pin.Model, data, fid: int, task, limits, w, opt: IKOptions):
    """Iterate the IK from ``config`` (updated in place) toward waypoint ``w``:
    (position error [m], orientation error [rad], iterations) where it stops, converged or
    after ``opt.max_iterations``."""
    import pink

    pin.framesForwardKinematics(model, data, config.q)
    rot = w.rotation if w.rotation is not None else data.oMf[fid].rotation.copy()
    task.set_target(pin.SE3(rot, w.position))
    target_rot = w.rotation
    e_p, e_r = _errors(data, fid, w.position, target_rot)
    it = 0
    while (e_p > opt.position_tolerance or e_r > opt.orientation_tolerance) and (
        it < opt.max_iterations
    ):
        dq = pink.solve_ik(
            config, [task], 1.0, solver=opt.solver, damping=opt.damping, limits=limits
        )
        config.integrate_inplace(dq, 1.0)
        pin.framesForwardKinematics(model, data, config.q)
        e_p, e_r = _errors(data, fid, w.position, target_rot)
        it += 1
    return e_p, e_r, it


def _not_reached(
    model: pin.Model,
    data,
    fid: int,
    q: np.ndarray,
    path: TaskPath,
    reach: float,
    names: list[str],
    opt: IKOptions,
    k: int,
    e_p: float,
    e_r: float,
    it: int,
) -> TaskSpaceError:
    """Why waypoint ``k`` was not reached at ``q``: a singularity (the stalled Jacobian's
    conditioning below ``opt.stall_singular_tolerance``), a joint at its limit (named), or
    neither (outside the workspace or too far a step)."""
    w = path.waypoints[k]
    at = _at_limit(model, q, names)
    what = f"|p - p_k| = {e_p:.3g} m" + (f", |R error| = {e_r:.3g} rad" if e_r else "")
    c = _conditioning(model, data, fid, q, path.oriented, reach)
    if at is None and c < opt.stall_singular_tolerance:
        return TaskSpaceError(
            f"singular configuration: not reached ({what} after {it} iterations) with "
            f"the task Jacobian's sigma_min / sigma_max = {c:.3g} < "
            f"{opt.stall_singular_tolerance:g} (the path runs into a singularity)",
            waypoint=k,
            time=w.time,
        )
    if at is not None:
        return TaskSpaceError(
            f"joint limit: not reached ({what} after {it} iterations) with the joint "
            "at its position limit",
            waypoint=k,
            joint=at,
            time=w.time,
        )
    return TaskSpaceError(
        f"not reached: {what} after {it} iterations (outside the workspace, or too "
        "far from the previous waypoint)",
        waypoint=k,
        time=w.time,
    )


def _check_reference(
    ref: SplineReference,
    path: TaskPath,
    lo: np.ndarray,
    hi: np.ndarray,
    vel: object,
    names: list[str],
) -> None:
    """The joint reference stays within [lo, hi] (n,) [rad] and |qd| <= ``vel`` (n,)
    [rad/s] between the waypoints too.

    Raises:
        TaskSpaceError: the first violation, with its waypoint, joint and time.
    """
    bad = first_violation(ref, lo, hi, np.asarray(vel))
    if bad is None:
        return
    where = f"between waypoints {bad.sample} and {bad.sample + 1}"
    raise TaskSpaceError(
        f"the joint reference reaches {bad.quantity} {bad.value:.6g} at t = {bad.time:.6g} "
        f"s ({where if bad.between else 'at the waypoint'}), outside the joint's "
        f"{bad.quantity} limit {bad.limit}",
        waypoint=bad.sample,
        joint=names[bad.joint],
        time=float(path.times[bad.sample]),
    )


def frame_placements(model: pin.Model, frame: str, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (N, 3) [m] and rotations (N, 3, 3) of ``frame`` at the configurations Q (N, n)."""
    fid = _frame_id(model, frame)
    data = model.createData()
    Q = np.asarray(Q, dtype=float).reshape(-1, model.nq)
    P = np.empty((Q.shape[0], 3))
    R = np.empty((Q.shape[0], 3, 3))
    for i, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        P[i] = data.oMf[fid].translation
        R[i] = data.oMf[fid].rotation
    return P, R


def end_effector_error(
    model: pin.Model, solution: IKSolution, t: np.ndarray, q: np.ndarray
) -> dict:
    """The closed loop's end-effector error against the path.

    Args:
        solution: the IK solution the controller tracked.
        t: recorded times (N,) [s]. q: recorded joint positions (N, n).

    Returns:
        ``max_m``, ``rms_m``: of |p(q(t)) - p(y_r(t))| over the record (the frame of the
        run against the frame of the reference), ``at_waypoints_max_m``: max |p(q(t_k)) -
        p_k| over the waypoints whose time is a recorded time (``waypoints_compared`` of
        them), and ``joint_max_abs_e_rad`` (per joint, over the record) beside it.
    """
    P, _ = frame_placements(model, solution.frame, q)
    y = solution.reference.sample(t)[0]
    Pr, _ = frame_placements(model, solution.frame, y)
    d = np.linalg.norm(P - Pr, axis=1)
    wt = solution.path.times
    idx = np.searchsorted(t, wt)
    hit = [(k, int(i)) for k, i in enumerate(idx) if i < t.size and abs(t[i] - wt[k]) < 1e-9]
    at = [float(np.linalg.norm(P[i] - solution.path.waypoints[k].position)) for k, i in hit]
    return {
        "frame": solution.frame,
        "max_m": float(d.max()),
        "rms_m": float(np.sqrt(np.mean(d * d))),
        "at_waypoints_max_m": max(at) if at else None,
        "waypoints_compared": len(at),
        "joint_max_abs_e_rad": np.abs(q - y).max(axis=0).tolist(),
    }
