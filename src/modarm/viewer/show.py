"""What ``modarm view`` shows: a cleared scene, the robot or its replay, a framed camera.

:func:`build_scene` is shared by the live viewer and the HTML export, so both
show the same thing; :func:`as_trajectory` turns any results form into a
:class:`~modarm.viewer.replay.Trajectory`.
"""

from __future__ import annotations

from pathlib import Path

import meshcat
import numpy as np
import pinocchio as pin

from modarm.errors import ResultsFormatError
from modarm.viewer.replay import Trajectory, draw_replay, reference_of
from modarm.viewer.scene import SceneOptions, draw_robot, frame_camera, set_background
from modarm.viewer.server import clear_scene


def as_trajectory(results) -> Trajectory | None:
    """Coerce ``results`` to a :class:`Trajectory`.

    Accepts ``None`` (no motion), a :class:`Trajectory`, a path to a results
    ``.npz``, a mapping with ``t``, ``q`` (and ``q_ref`` or ``y``) or an object
    with those attributes (e.g. :class:`modarm.results.SimulationResult`).

    Raises:
        ResultsFormatError: ``results`` has no ``t`` / ``q``.
    """
    if results is None or isinstance(results, Trajectory):
        return results
    if isinstance(results, (str, Path)):
        return Trajectory.from_npz(results)
    if hasattr(results, "keys"):
        get = results.get
    else:

        def get(key):
            return getattr(results, key, None)

    t, q = get("t"), get("q")
    if t is None or q is None:
        raise ResultsFormatError(
            f"cannot replay a {type(results).__name__}: it needs 't' (T,) and 'q' (T, n) "
            "(and optionally the reference 'q_ref' or 'y' (T, n))"
        )
    return Trajectory(np.asarray(t), np.asarray(q), reference_of(get))


def build_scene(
    vis: meshcat.Visualizer,
    robot,
    results=None,
    *,
    options: SceneOptions | None = None,
    fps: float = 30.0,
) -> None:
    """Clear ``vis``, then draw ``robot`` (and replay ``results`` if given).

    This is what ``modarm view`` shows, live or exported.
    """
    clear_scene(vis)
    set_background(vis)
    trajectory = as_trajectory(results)
    if trajectory is None:
        scenes = [(draw_robot(vis, robot, options=options), pin.neutral(robot.model)[None, :])]
        paths = []
    else:
        replay = draw_replay(vis, robot, trajectory, fps=fps, options=options)
        stride = max(1, len(replay.frames.t) // 20)
        scenes = [(replay.robot, replay.frames.q[::stride])]
        paths = [replay.actual_path]
        if replay.ghost is not None:
            scenes.append((replay.ghost, replay.frames.q_ref[::stride]))
            paths.append(replay.desired_path)
    points = [
        placement.transform[:3, 3:]
        for scene, configurations in scenes
        for q in configurations
        for placement in scene.placements(q).values()
    ]
    frame_camera(vis, np.concatenate(points + paths, axis=1))
