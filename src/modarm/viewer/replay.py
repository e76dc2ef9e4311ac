"""Replay a simulation as a Meshcat animation with a scrubbable timeline.

A :class:`Trajectory` holds the sampled joint positions ``q(t)`` and the
reference ``q_ref(t)`` of a results file. :func:`draw_replay` resamples it on a
uniform grid of ``fps`` frames per second (linear interpolation), turns every
frame into the world placements of the robot's nodes (forward kinematics) and
sends them as one ``meshcat.animation.Animation``; the browser's *Animations*
panel then plays, pauses and scrubs it, animation time ``tau = t - t[0]`` [s].
The reference motion drives a translucent ghost robot (drawn without depth
writes or tests, so it never z-fights with the robot), and the end effector's
actual path ``p(q(t))`` and desired path ``p(q_ref(t))`` are drawn as tubes
(:mod:`modarm.viewer.paths`).
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation

from modarm.errors import DimensionError, ResultsFormatError, ViewerError
from modarm.results.files import RECORD_KEY
from modarm.viewer.paths import (
    ACTUAL_PATH_COLOR,
    DESIRED_PATH_COLOR,
    DESIRED_PATH_OPACITY,
    DESIRED_RADIUS_RATIO,
    draw_path,
    path_radius,
)
from modarm.viewer.scene import GHOST_COLOR, GHOST_MATERIAL, RobotScene, SceneOptions, draw_robot

#: Field names read from a results ``.npz`` (:mod:`modarm.results.result`).
TIME_FIELD, Q_FIELD = "t", "q"
#: Names the reference motion may have, first match wins (``y`` in :mod:`modarm.results.result`).
Q_REF_FIELDS = ("q_ref", "y")


def controller_label(record) -> str | None:
    """The controller's name in a results record (``label``, else ``controller.label``
    or ``controller.name``), or ``None``."""
    if not isinstance(record, dict):
        return None
    ctrl = record.get("controller") if isinstance(record.get("controller"), dict) else {}
    for value in (record.get("label"), ctrl.get("label"), ctrl.get("name")):
        if value:
            return str(value)
    return None


def reference_of(get) -> object | None:
    """The first of :data:`Q_REF_FIELDS` that ``get(name)`` returns (not ``None``)."""
    for name in Q_REF_FIELDS:
        value = get(name)
        if value is not None:
            return value
    return None


@dataclass(frozen=True)
class Trajectory:
    """Sampled joint motion.

    Attributes:
        t: (T,) strictly increasing sample times [s], T >= 2.
        q: (T, n) actual joint positions [rad] or [m].
        q_ref: (T, n) reference joint positions, or ``None``.
        controller: name of the controller that produced the motion, or ``None``.
    """

    t: np.ndarray
    q: np.ndarray
    q_ref: np.ndarray | None = None
    controller: str | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        q = np.asarray(self.q, dtype=float)
        if t.ndim != 1 or t.shape[0] < 2:
            raise DimensionError("t", "(T,) with T >= 2", t.shape)
        if q.ndim != 2 or q.shape[0] != t.shape[0]:
            raise DimensionError("q", f"({t.shape[0]}, n)", q.shape)
        if not (np.all(np.isfinite(t)) and np.all(np.diff(t) > 0.0)):
            raise ResultsFormatError("'t' must be finite and strictly increasing")
        if not np.all(np.isfinite(q)):
            raise ResultsFormatError("'q' contains non-finite values")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "q", q)
        if self.q_ref is not None:
            q_ref = np.asarray(self.q_ref, dtype=float)
            if q_ref.shape != q.shape:
                raise DimensionError("q_ref", q.shape, q_ref.shape)
            if not np.all(np.isfinite(q_ref)):
                raise ResultsFormatError("'q_ref' contains non-finite values")
            object.__setattr__(self, "q_ref", q_ref)

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.q.shape[1]

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` [s]."""
        return float(self.t[-1] - self.t[0])

    @classmethod
    def from_npz(cls, path: str | Path) -> Trajectory:
        """Read ``t`` (T,), ``q`` (T, n) and, if present, the reference ``q_ref`` or
        ``y`` (T, n) from a results file (:meth:`modarm.results.result.SimulationResult.save`).

        Raises:
            ResultsFormatError: the file is missing, unreadable or lacks ``t`` / ``q``.
        """
        path = Path(path)
        if not path.is_file():
            raise ResultsFormatError("results file not found", source=str(path))
        try:
            with np.load(path, allow_pickle=False) as npz:
                fields = {k: npz[k] for k in npz.files}
        except (OSError, ValueError, zipfile.BadZipFile) as err:
            raise ResultsFormatError(f"not a readable .npz file ({err})", source=str(path)) from err
        missing = [k for k in (TIME_FIELD, Q_FIELD) if k not in fields]
        if missing:
            raise ResultsFormatError(
                f"missing field(s) {', '.join(missing)}; fields present: "
                f"{', '.join(sorted(fields)) or '(none)'}",
                source=str(path),
            )
        label = None
        if RECORD_KEY in fields:  # the record inside the .npz (modarm.results.files)
            try:
                label = controller_label(json.loads(str(fields[RECORD_KEY])))
            except ValueError:
                label = None  # the record only names the controller; the motion is intact
        try:
            return cls(fields[TIME_FIELD], fields[Q_FIELD], reference_of(fields.get), label)
        except ResultsFormatError as err:
            raise ResultsFormatError(str(err), source=str(path)) from err

    def resample(self, fps: float) -> Trajectory:
        """Linear interpolation on ``t[0] + k / fps``, k = 0 .. floor(duration * fps).

        The last sample ``t[-1]`` is appended when the grid does not reach it.
        """
        if not (np.isfinite(fps) and fps > 0.0):
            raise ViewerError(f"fps must be positive, got {fps}")
        count = int(np.floor(self.duration * fps + 1e-9)) + 1
        grid = self.t[0] + np.arange(count) / fps
        if grid[-1] < self.t[-1] - 1e-9:
            grid = np.append(grid, self.t[-1])

        def interp(x: np.ndarray) -> np.ndarray:
            return np.stack([np.interp(grid, self.t, x[:, j]) for j in range(x.shape[1])], 1)

        ref = None if self.q_ref is None else interp(self.q_ref)
        return Trajectory(grid, interp(self.q), ref, self.controller)


@dataclass(frozen=True)
class Replay:
    """What :func:`draw_replay` drew.

    Attributes:
        robot: the animated robot (actual motion).
        ghost: the translucent reference robot, or ``None`` without ``q_ref``.
        frames: the resampled trajectory the animation was built from.
        fps: animation frames per second [1/s].
        path_times: (K,) times of the path points [s] (``path_rate`` per second).
        actual_path: (3, K) end-effector positions along ``q`` [m].
        desired_path: (3, K) end-effector positions along ``q_ref`` [m], or ``None``.
        animation: the Meshcat animation that was sent.
    """

    robot: RobotScene
    ghost: RobotScene | None
    frames: Trajectory
    fps: float
    path_times: np.ndarray
    actual_path: np.ndarray
    desired_path: np.ndarray | None
    animation: Animation


def tool_positions(model: pin.Model, frame_id: int, q: np.ndarray) -> np.ndarray:
    """(3, K) world positions [m] of frame ``frame_id`` for each row of ``q`` (K, nq)."""
    data = model.createData()
    out = np.empty((3, q.shape[0]))
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        out[:, k] = data.oMf[frame_id].translation
    return out


def tool_frame_id(robot) -> int:
    """Pinocchio frame id of ``robot.tool_frame`` (the last frame if it has none).

    Raises:
        ViewerError: ``robot.tool_frame`` is not a frame of the model.
    """
    model = robot.model
    name = getattr(robot, "tool_frame", None)
    if name is None:
        return model.nframes - 1
    if not model.existFrame(name):
        valid = ", ".join(f.name for f in model.frames)
        raise ViewerError(f"tool frame '{name}' is not in the model; frames: {valid}")
    return model.getFrameId(name)


def build_animation(
    scenes: list[tuple[RobotScene, np.ndarray]], fps: float, vis: meshcat.Visualizer
) -> Animation:
    """One animation clip per node of each scene, frame k at time k / fps [s].

    Args:
        scenes: (scene, Q) pairs, Q (K, nq) the configuration of each frame.
        fps: frames per second [1/s].
        vis: the visualizer whose path the node paths are relative to.
    """
    anim = Animation(default_framerate=fps)
    for scene, configurations in scenes:
        for k, qk in enumerate(configurations):
            frame = anim.at_frame(vis, k)
            for path, placement in scene.placements(qk).items():
                frame[path].set_transform(placement.transform)
                if not np.allclose(placement.scale, 1.0):
                    frame[path].set_property("scale", "vector3", list(map(float, placement.scale)))
    return anim


def draw_replay(
    vis: meshcat.Visualizer,
    robot,
    trajectory: Trajectory,
    *,
    fps: float = 30.0,
    path_rate: float = 120.0,
    options: SceneOptions | None = None,
    play: bool = True,
    path_radius_m: float | None = None,
) -> Replay:
    """Draw the robot, its ghost and both end-effector paths, and send the animation.

    Args:
        vis: a Meshcat visualizer (live or offline recorder).
        robot: the robot (``model``, ``visual_model``, ``instances``, ``tool_frame``).
        trajectory: the motion; ``trajectory.n`` must equal ``robot.model.nq``.
        fps: animation frame rate [1/s].
        path_rate: points per second of the end-effector paths [1/s] (a 20 s run
            recorded at 10 kHz is drawn with 2400 points, not 200 000).
        options: frames and joint axes on the actual robot.
        play: start playing at once. meshcat 0.3.2 only evaluates an animation
            that has been played, so with ``False`` the timeline scrubs only after
            the user has pressed *play* once.
        path_radius_m: radius of the actual path's tube [m] (default: from the
            extent of the robot and the paths, :func:`modarm.viewer.paths.path_radius`).

    Raises:
        DimensionError: the trajectory's joint count differs from the robot's.
    """
    nq = robot.model.nq
    if trajectory.n != nq:
        raise DimensionError(
            "q", f"(T, {nq}) for robot '{getattr(robot, 'name', '?')}'", trajectory.q.shape
        )
    frames = trajectory.resample(fps)
    actual = draw_robot(vis, robot, name="robot", options=options)
    ghost = None
    pairs = [(actual, frames.q)]
    if frames.q_ref is not None:
        ghost = draw_robot(vis, robot, name="ghost", color=GHOST_COLOR, material=GHOST_MATERIAL)
        pairs.append((ghost, frames.q_ref))
    fid = tool_frame_id(robot)
    path_samples = trajectory.resample(path_rate)
    actual_path = tool_positions(robot.model, fid, path_samples.q)
    desired_path = None
    if path_samples.q_ref is not None:
        desired_path = tool_positions(robot.model, fid, path_samples.q_ref)
    origins = [pl.transform[:3, 3:] for pl in actual.placements(frames.q[0]).values()]
    extent = np.hstack([actual_path, *origins] + ([] if desired_path is None else [desired_path]))
    radius = path_radius_m if path_radius_m is not None else path_radius(extent)
    draw_path(vis, "actual", actual_path, ACTUAL_PATH_COLOR, radius)
    if desired_path is not None:
        draw_path(
            vis,
            "desired",
            desired_path,
            DESIRED_PATH_COLOR,
            DESIRED_RADIUS_RATIO * radius,
            DESIRED_PATH_OPACITY,
        )
    for scene, configurations in pairs:
        scene.display(configurations[0])
    anim = build_animation(pairs, fps, vis)
    vis.set_animation(anim, play=play, repetitions=1)
    return Replay(actual, ghost, frames, fps, path_samples.t, actual_path, desired_path, anim)
