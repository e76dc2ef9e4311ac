"""Replays: trajectory checks, resampling, the animation keys and the end-effector paths."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from viewer_fixtures import paper_b, synthetic_motion  # noqa: F401 - fixtures

from modarm.errors import DimensionError, ResultsFormatError
from modarm.results.result import SimulationResult
from modarm.viewer.html import recording_visualizer
from modarm.viewer.paths import SIDES
from modarm.viewer.replay import Trajectory, draw_replay, tool_frame_id


def decoded(recorder) -> list[dict]:
    return [umsgpack.unpackb(c) for c in recorder.commands]


def clip_of(animation_command: dict, path: str) -> dict:
    for entry in animation_command["animations"]:
        if entry["path"] == f"/meshcat/{path}":
            return entry["clip"]
    raise AssertionError(f"no clip for {path}")


def track(clip: dict, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(frames, values) of one track of a clip."""
    keys = next(t for t in clip["tracks"] if t["name"] == f".{name}")["keys"]
    return np.array([k["time"] for k in keys]), np.array([k["value"] for k in keys])


def quaternion_matrix(xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = xyzw
    return pin.Quaternion(w, x, y, z).toRotationMatrix()


def test_trajectory_rejects_bad_arrays():
    t = np.linspace(0.0, 1.0, 5)
    q = np.zeros((5, 2))
    with pytest.raises(DimensionError, match="'q'"):
        Trajectory(t, np.zeros((4, 2)))
    with pytest.raises(DimensionError, match="'t'"):
        Trajectory(t[:1], q[:1])
    with pytest.raises(ResultsFormatError, match="increasing"):
        Trajectory(t[::-1], q)
    with pytest.raises(ResultsFormatError, match="non-finite"):
        Trajectory(t, np.full((5, 2), np.nan))
    with pytest.raises(DimensionError, match="'q_ref'"):
        Trajectory(t, q, np.zeros((5, 3)))


def test_resampling_reproduces_a_linear_motion_exactly():
    rng = np.random.default_rng(0)
    t = np.concatenate([[0.25], np.sort(rng.uniform(0.3, 3.0, 38)), [3.1]])
    a, b = rng.normal(size=2), rng.normal(size=2)
    motion = Trajectory(t, a + np.outer(t, b), 2 * a + np.outer(t, b))
    frames = motion.resample(fps=10.0)
    np.testing.assert_allclose(np.diff(frames.t[:-1]), 0.1, atol=1e-12)
    assert frames.t[0] == t[0] and frames.t[-1] == t[-1]
    np.testing.assert_allclose(frames.q, a + np.outer(frames.t, b), atol=1e-12)
    np.testing.assert_allclose(frames.q_ref, 2 * a + np.outer(frames.t, b), atol=1e-12)


def test_results_written_by_the_simulator_load_with_their_reference(tmp_path):
    rng = np.random.default_rng(1)
    n, count = 2, 30
    t = np.linspace(0.0, 1.5, count)
    arrays = {k: rng.normal(size=(count, n)) for k in ("q", "qd", "tau", "y", "yd", "ydd")}
    record = {"controller": {"name": "pd", "label": "PD (paper gains)"}}
    result = SimulationResult(t=t, t_z=t, z=rng.normal(size=(count, 3)), **arrays, record=record)
    npz, _ = result.save(tmp_path / "run")
    motion = Trajectory.from_npz(npz)
    assert motion.controller == "PD (paper gains)"  # named in the legend
    np.testing.assert_array_equal(motion.t, t)
    np.testing.assert_array_equal(motion.q, arrays["q"])
    np.testing.assert_array_equal(motion.q_ref, arrays["y"])


def test_results_without_q_name_the_file_and_the_fields(tmp_path):
    path = tmp_path / "bad.npz"
    np.savez(path, t=np.arange(3.0), qd=np.zeros((3, 2)))
    with pytest.raises(ResultsFormatError) as err:
        Trajectory.from_npz(path)
    assert "bad.npz" in str(err.value) and "missing field(s) q" in str(err.value)
    assert "qd, t" in str(err.value)
    with pytest.raises(ResultsFormatError, match="not found"):
        Trajectory.from_npz(tmp_path / "absent.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ResultsFormatError, match="junk.npz"):
        Trajectory.from_npz(tmp_path / "junk.npz")


def test_animation_keys_are_forward_kinematics_of_the_frames(paper_b):  # noqa: F811
    motion = synthetic_motion()
    fps = 20.0
    vis, recorder = recording_visualizer()
    replay = draw_replay(vis, paper_b, motion, fps=fps)
    animation = [c for c in decoded(recorder) if c["type"] == "set_animation"][-1]
    frames = replay.frames
    assert len(frames.t) == round(motion.duration * fps) + 1
    model = paper_b.model
    data, gdata = model.createData(), paper_b.visual_model.createData()
    for scene, configurations in ((replay.robot, frames.q), (replay.ghost, frames.q_ref)):
        for gid, path in enumerate(scene.geometry_paths):
            clip = clip_of(animation, path)
            assert clip["fps"] == fps
            times, positions = track(clip, "position")
            _, quaternions = track(clip, "quaternion")
            np.testing.assert_array_equal(times, np.arange(len(frames.t)))
            for k in (0, len(times) // 3, len(times) - 1):
                pin.forwardKinematics(model, data, configurations[k])
                pin.updateGeometryPlacements(model, data, paper_b.visual_model, gdata)
                np.testing.assert_allclose(positions[k], gdata.oMg[gid].translation, atol=1e-12)
                np.testing.assert_allclose(
                    quaternion_matrix(quaternions[k]), gdata.oMg[gid].rotation, atol=1e-9
                )
    # The timeline spans the whole run: last key at (T - 1) / fps = duration.
    assert (len(frames.t) - 1) / fps == pytest.approx(motion.duration)


def test_end_effector_paths_are_the_tool_frame_along_q_and_q_ref(paper_b):  # noqa: F811
    motion = synthetic_motion()
    vis, recorder = recording_visualizer()
    replay = draw_replay(vis, paper_b, motion)
    fid = tool_frame_id(paper_b)
    assert paper_b.model.frames[fid].name == paper_b.tool_frame
    lines = {
        c["path"].rsplit("/", 1)[1]: c
        for c in decoded(recorder)
        if c["type"] == "set_object" and "/paths/" in c["path"]
    }
    assert set(lines) == {"actual", "desired"}
    data = paper_b.model.createData()
    returned = {"actual": replay.actual_path, "desired": replay.desired_path}
    np.testing.assert_allclose(np.diff(replay.path_times), 1.0 / 120.0, atol=1e-12)
    for name, q in (("actual", motion.q), ("desired", motion.q_ref)):
        array = lines[name]["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
        rings = np.frombuffer(array.data, dtype=np.float32).reshape(-1, SIDES, 3)
        assert rings.shape[0] == len(replay.path_times)
        drawn = rings.astype(float).mean(axis=1)  # each tube ring is centred on its point
        np.testing.assert_allclose(drawn, returned[name].T, atol=1e-6)
        for k in (0, 50, len(replay.path_times) - 1):
            qk = [np.interp(replay.path_times[k], motion.t, q[:, j]) for j in range(q.shape[1])]
            pin.framesForwardKinematics(paper_b.model, data, np.array(qk))
            np.testing.assert_allclose(drawn[k], data.oMf[fid].translation, atol=1e-6)
    # The ghost leads the robot by 0.2 s, so the two paths differ.
    assert np.abs(replay.actual_path - replay.desired_path).max() > 0.01


def test_joint_count_mismatch_is_a_dimension_error(paper_b):  # noqa: F811
    t = np.linspace(0.0, 1.0, 4)
    vis, _ = recording_visualizer()
    with pytest.raises(DimensionError, match="paper_b"):
        draw_replay(vis, paper_b, Trajectory(t, np.zeros((4, 3))))
