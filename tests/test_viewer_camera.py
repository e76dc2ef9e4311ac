"""Camera framing, planar/top views and path tubes (on a command recorder, no browser)."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
import umsgpack
from viewer_fixtures import paper_b, synthetic_motion  # noqa: F401 - fixtures

from modarm.assembly.robot import build_robot
from modarm.assembly.spec import Pose, load_assembly
from modarm.util.paths import ASSEMBLIES_DIR
from modarm.viewer.camera import (
    ASPECT,
    FOV_DEG,
    SHIFTED_NODES,
    fit_distance,
    frame_camera,
    motion_plane_normal,
)
from modarm.viewer.html import recording_visualizer
from modarm.viewer.paths import tube_geometry
from modarm.viewer.show import build_scene


def _inside_frustum(points, position, target):
    """Angles of ``points`` off the view axis, vertically and horizontally [deg]."""
    back = (position - target) / np.linalg.norm(position - target)
    right = np.cross([0.0, 0.0, 1.0], back)
    right /= np.linalg.norm(right)
    up = np.cross(back, right)
    rel = points - position[:, None]
    depth = -(back @ rel)
    assert np.all(depth > 0), "a point is behind the camera"
    return np.degrees(np.arctan(np.abs(up @ rel) / depth)), np.degrees(
        np.arctan(np.abs(right @ rel) / depth)
    )


def test_camera_holds_the_bounding_box_and_orbits_its_centre():
    vis, recorder = recording_visualizer()
    rng = np.random.default_rng(3)
    points = rng.normal(size=(3, 50)) * [[0.1], [0.5], [0.05]] + [[2.0], [1.0], [0.5]]
    view = frame_camera(vis, points, margin=0.0)
    lo, hi = points.min(axis=1), points.max(axis=1)
    np.testing.assert_allclose(view.target, 0.5 * (lo + hi))
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True)))).T
    vertical, horizontal = _inside_frustum(corners, view.position, view.target)
    half = np.degrees(np.arctan(np.tan(np.radians(FOV_DEG / 2)) * ASPECT))
    assert vertical.max() <= FOV_DEG / 2 + 1e-9 and horizontal.max() <= half + 1e-9
    # tight: the box fills most of the view (within the 1.15 distance margin)
    assert max(vertical.max() / (FOV_DEG / 2), horizontal.max() / half) > 0.8
    # a cloud long along y is not looked at along y
    assert abs(view.direction[1]) < 0.9
    sent = [umsgpack.unpackb(c) for c in recorder.commands]
    shifts = {c["path"]: c["matrix"] for c in sent if c["type"] == "set_transform"}
    for node in SHIFTED_NODES:
        m = np.array(shifts[node]).reshape(4, 4, order="F")
        np.testing.assert_allclose(m[:3, 3], -view.target, atol=1e-6)
    cam = sent[-1]
    rel = view.position - view.target
    assert cam["path"] == "/Cameras/default/rotated/<object>"
    assert cam["value"] == pytest.approx([rel[0], rel[2], -rel[1]])


def test_fit_distance_is_the_tightest_one():
    target = np.zeros(3)
    direction = np.array([1.0, 0.0, 0.0])
    corner = np.array([[0.0], [0.0], [1.0]])  # 1 m above the target, in the image plane
    d = fit_distance(corner, target, direction)
    assert d == pytest.approx(1.0 / np.tan(np.radians(FOV_DEG / 2)))


def _paper(stem, rpy=None):
    spec = load_assembly(ASSEMBLIES_DIR / f"{stem}.yaml")
    if rpy is not None:
        spec = dataclasses.replace(spec, base=Pose(rpy=rpy))
    return build_robot(spec)


def test_planar_robots_are_seen_face_on_and_from_above_when_horizontal():
    vertical_plane = _paper("paper_a")  # parallel axes, horizontal: moves in a vertical plane
    q = np.random.default_rng(0).uniform(-3, 3, size=(5, 2))
    n = motion_plane_normal(vertical_plane.model, q)
    assert n is not None and abs(n[2]) < 1e-9
    view = build_scene(recording_visualizer()[0], vertical_plane).camera
    assert not view.top and abs(view.direction @ n) > np.cos(0.3)

    horizontal = _paper("paper_a", rpy=(0.0, 0.0, 0.0))  # axes vertical: a horizontal plane
    n = motion_plane_normal(horizontal.model, q)
    assert n is not None and abs(abs(n[2]) - 1.0) < 1e-9
    view = build_scene(recording_visualizer()[0], horizontal).camera
    assert view.top and view.direction[2] > 0.95

    assert motion_plane_normal(_paper("paper_b").model, q) is None  # perpendicular axes


def test_tube_rings_are_centred_on_the_path_at_the_radius():
    s = np.linspace(0.0, 1.0, 40)
    points = np.stack([np.cos(3 * s), np.sin(3 * s), 0.2 * s])
    points[:, 10] = points[:, 9]  # a repeated point must not break the frames
    vertices, faces = tube_geometry(points, 0.01, sides=8)
    rings = vertices.reshape(40, 8, 3).astype(float)
    np.testing.assert_allclose(rings.mean(axis=1), points.T, atol=1e-6)
    np.testing.assert_allclose(
        np.linalg.norm(rings - points.T[:, None, :], axis=2), 0.01, rtol=1e-5
    )
    assert faces.shape == (2 * 8 * 39, 3) and faces.max() == 40 * 8 - 1


def test_replay_paths_are_tubes_around_forward_kinematics(paper_b):  # noqa: F811
    vis, recorder = recording_visualizer()
    build_scene(vis, paper_b, synthetic_motion())
    sent = [umsgpack.unpackb(c) for c in recorder.commands]
    tubes = {c["path"]: c for c in sent if c["type"] == "set_object" and "/paths/" in c["path"]}
    assert set(tubes) == {"/meshcat/modarm/paths/actual", "/meshcat/modarm/paths/desired"}
    desired = tubes["/meshcat/modarm/paths/desired"]["object"]
    assert desired["geometries"][0]["type"] == "BufferGeometry"
    assert 0.0 < desired["materials"][0]["opacity"] < 1.0
    legend = next(c for c in sent if c["path"] == "/meshcat/modarm/info")
    labels = [e["label"] for e in legend["value"]["entries"]]
    assert labels == [
        "robot (one colour per module)",
        "ghost = reference q_ref(t)",
        "actual end-effector path",
        "desired end-effector path",
    ]
