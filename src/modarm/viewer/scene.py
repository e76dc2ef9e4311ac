"""A robot's visual geometry in Meshcat, one colour per module instance.

:func:`draw_robot` loads every visual geometry object of a robot under
``/meshcat/modarm/<name>/visuals`` with Pinocchio's ``MeshcatVisualizer``,
painting the links of each module instance in that instance's colour, and can
add a triad (x red, y green, z blue) at every connector frame and a line along
every joint axis. It returns a :class:`RobotScene`, which knows the Meshcat path
and the world placement of every node it drew for any configuration ``q``, so
the same object poses the robot live (:meth:`RobotScene.display`) and feeds
animations (:mod:`modarm.viewer.replay`).

The robot argument is a :class:`modarm.assembly.robot.Robot` (``model``, ``visual_model``,
``instances``); any object with those attributes works.
"""

from __future__ import annotations

import colorsys
import contextlib
import io
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from pinocchio.visualize import MeshcatVisualizer

from modarm.errors import DimensionError, ViewerError
from modarm.util.colors import PALETTE, RGBA
from modarm.viewer.server import ROOT

#: Colour of the reference ("ghost") robot; the alpha makes it translucent.
GHOST_COLOR: RGBA = (0.55, 0.62, 0.95, 0.4)
#: Material settings of the ghost. It neither writes nor tests depth, so it is
#: blended over the robot wherever the two overlap and can never z-fight with
#: it (coincident surfaces with depth testing pass or fail pixel by pixel);
#: front faces only, so each ghost surface is blended once.
GHOST_MATERIAL = {"depthWrite": False, "depthTest": False, "side": 0}

_TRIAD_POSITIONS = np.array(
    [[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 1, 0], [0, 0, 0], [0, 0, 1]], dtype=np.float32
).T  # (3, 6)
_TRIAD_COLORS = np.array(
    [[1, 0, 0], [1, 0, 0], [0, 0.8, 0], [0, 0.8, 0], [0, 0, 1], [0, 0, 1]], dtype=np.float32
).T  # (3, 6)
_AXIS_COLOR = 0xFFD400
#: Background colour (r, g, b in [0, 1]) set by :func:`set_background`.
BACKGROUND_RGB = (0.92, 0.92, 0.92)
_MIN_HUE_GAP = 1.0 / 24.0  # 15 deg of hue


@dataclass(frozen=True)
class SceneOptions:
    """What to draw besides the visual geometry.

    Attributes:
        frames: draw a triad at every connector frame (fixed frames of the URDF).
        joint_axes: draw each joint's axis as a line through the joint origin.
        axis_length: length of the triad arms and of the joint-axis lines [m].
    """

    frames: bool = False
    joint_axes: bool = False
    axis_length: float = 0.1

    def __post_init__(self) -> None:
        if not (np.isfinite(self.axis_length) and self.axis_length > 0.0):
            raise ViewerError(f"axis_length must be a positive length [m], got {self.axis_length}")


@dataclass(frozen=True)
class Placement:
    """World placement of one Meshcat node.

    Attributes:
        transform: (4, 4) homogeneous transform world <- node, without scaling.
        scale: (3,) scale applied to the node's geometry (mesh scale), 1 for none.
    """

    transform: np.ndarray
    scale: np.ndarray

    def matrix(self) -> np.ndarray:
        """(4, 4) transform with the scale folded into the rotation columns."""
        out = self.transform.copy()
        out[:3, :3] = out[:3, :3] * self.scale[None, :]
        return out


@dataclass(frozen=True)
class RobotScene:
    """The nodes :func:`draw_robot` created and how to place them.

    Attributes:
        name: node name under ``/meshcat/modarm`` (``robot``, ``ghost``).
        model: the Pinocchio model the placements are computed with.
        geometry_paths: Meshcat path (relative to the visualizer root) per visual
            geometry object, in ``visual_model.geometryObjects`` order.
        frame_paths: Meshcat path per drawn connector frame, keyed by frame id.
        axis_paths: Meshcat path per drawn joint axis, keyed by joint id.
        colors: colour per instance name (empty for a uniformly coloured robot).
        geometry_colors: colour used per geometry object name.
    """

    name: str
    model: pin.Model
    visual_model: pin.GeometryModel
    viewer: meshcat.Visualizer
    geometry_paths: tuple[str, ...]
    frame_paths: Mapping[int, str] = field(default_factory=dict)
    axis_paths: Mapping[int, str] = field(default_factory=dict)
    colors: Mapping[str, RGBA] = field(default_factory=dict)
    geometry_colors: Mapping[str, RGBA] = field(default_factory=dict)

    @property
    def root(self) -> str:
        """Meshcat path of this robot's group, e.g. ``modarm/robot``."""
        return f"{ROOT}/{self.name}"

    def placements(self, q: np.ndarray) -> dict[str, Placement]:
        """World placement of every node at configuration ``q``.

        Args:
            q: (nq,) joint positions [rad] or [m].
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise DimensionError("q", (self.model.nq,), q.shape)
        data = self.model.createData()
        gdata = self.visual_model.createData()
        pin.forwardKinematics(self.model, data, q)
        pin.updateFramePlacements(self.model, data)
        pin.updateGeometryPlacements(self.model, data, self.visual_model, gdata)
        out: dict[str, Placement] = {}
        ones = np.ones(3)
        for gid, path in enumerate(self.geometry_paths):
            scale = np.asarray(self.visual_model.geometryObjects[gid].meshScale, dtype=float)
            out[path] = Placement(gdata.oMg[gid].homogeneous.copy(), scale.copy())
        for fid, path in self.frame_paths.items():
            out[path] = Placement(data.oMf[fid].homogeneous.copy(), ones)
        for jid, path in self.axis_paths.items():
            out[path] = Placement(data.oMi[jid].homogeneous.copy(), ones)
        return out

    def extent_points(self, q: np.ndarray) -> np.ndarray:
        """(3, N) world points [m] bounding the drawing at ``q``: the 8 corners of each
        geometry's local bounding box (its origin if the box is unknown) and the
        origins of the frame and axis markers."""
        cols = [visual_extent_points(self.model, self.visual_model, q)]
        placements = self.placements(q)
        for path in (*self.frame_paths.values(), *self.axis_paths.values()):
            cols.append(placements[path].transform[:3, 3:])
        return np.concatenate(cols, axis=1)

    def display(self, q: np.ndarray) -> None:
        """Pose the drawn robot at configuration ``q`` (live ``set_transform``)."""
        for path, placement in self.placements(q).items():
            self.viewer[path].set_transform(placement.matrix())


def visual_extent_points(model: pin.Model, visual_model: pin.GeometryModel, q) -> np.ndarray:
    """(3, 8 G) world corners [m] of every visual geometry's local bounding box at ``q``
    (a geometry whose box is unknown contributes its origin 8 times)."""
    data, gdata = model.createData(), visual_model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pin.updateGeometryPlacements(model, data, visual_model, gdata)
    cols = []
    for gid, go in enumerate(visual_model.geometryObjects):
        box = _local_box(go)
        local = np.zeros((3, 8)) if box is None else box * np.asarray(go.meshScale)[:, None]
        placement = gdata.oMg[gid]
        cols.append(placement.rotation @ local + placement.translation[:, None])
    return np.concatenate(cols, axis=1)


def default_axis_length(robot, fraction: float = 0.15) -> float:
    """Marker length [m]: ``fraction`` of the robot's bounding-box diagonal at rest,
    so that triads and joint axes stick out of the links (at least 0.05 m)."""
    points = visual_extent_points(robot.model, robot.visual_model, pin.neutral(robot.model))
    diagonal = float(np.linalg.norm(points.max(axis=1) - points.min(axis=1)))
    return max(0.05, fraction * diagonal)


def _local_box(go: pin.GeometryObject) -> np.ndarray | None:
    """(3, 8) corners of a geometry's bounding box in its own frame, or ``None``."""
    geometry = go.geometry
    try:
        geometry.computeLocalAABB()
        lo, hi = np.asarray(geometry.aabb_local.min_), np.asarray(geometry.aabb_local.max_)
    except (AttributeError, RuntimeError):
        return None
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return None
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    ).T


def instance_colors(robot) -> dict[str, RGBA]:
    """One distinct colour per module instance.

    The instances' own colours (``robot.instances[i].color``) are kept when every
    one is set and their hues differ by at least 15 deg (or the colours are
    otherwise pairwise distinct greys); otherwise :data:`modarm.util.colors.PALETTE` is used in
    instance order.
    """
    instances = tuple(getattr(robot, "instances", ()) or ())
    own = [getattr(inst, "color", None) for inst in instances]
    if own and all(c is not None and len(c) == 4 for c in own) and _distinct(own):
        return {inst.name: tuple(float(x) for x in inst.color) for inst in instances}
    return {inst.name: PALETTE[i % len(PALETTE)] for i, inst in enumerate(instances)}


def _distinct(colors: Sequence[Sequence[float]]) -> bool:
    hls = [colorsys.rgb_to_hls(*map(float, c[:3])) for c in colors]
    for i in range(len(hls)):
        for j in range(i):
            dh = abs(hls[i][0] - hls[j][0])
            dh = min(dh, 1.0 - dh)
            both_saturated = hls[i][2] > 0.2 and hls[j][2] > 0.2
            if both_saturated and dh < _MIN_HUE_GAP:
                return False
            if not both_saturated and np.allclose(colors[i][:3], colors[j][:3], atol=0.1):
                return False
    return True


def link_owner(robot) -> dict[str, str]:
    """Instance name per URDF link name (links of no instance are absent)."""
    owner: dict[str, str] = {}
    for inst in getattr(robot, "instances", ()) or ():
        for link in inst.links:
            owner[link] = inst.name
    return owner


def connector_frame_ids(model: pin.Model) -> list[int]:
    """Frames drawn as connector triads.

    The assembler adds every module connector to the model as an operational
    frame (``<instance>_<connector>_connector``); those are the ``OP_FRAME``
    frames. A model without any (a plain URDF) gets its fixed links instead:
    ``BODY`` frames attached by a ``FIXED_JOINT`` (the ``universe`` excluded).
    """
    ops = [fid for fid, f in enumerate(model.frames) if f.type == pin.FrameType.OP_FRAME]
    if ops:
        return ops
    return [
        fid
        for fid, f in enumerate(model.frames)
        if fid > 0
        and f.type == pin.FrameType.BODY
        and model.frames[f.parentFrame].type == pin.FrameType.FIXED_JOINT
    ]


def joint_axis(model: pin.Model, joint_id: int) -> np.ndarray:
    """Unit axis (3,) of a 1-DOF joint in its own frame (angular part for revolute
    joints, linear part for prismatic ones)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    s = np.asarray(data.joints[joint_id].S).reshape(6, -1)[:, 0]
    lin, ang = s[:3], s[3:]
    axis = ang if np.linalg.norm(ang) > 1e-12 else lin
    return axis / np.linalg.norm(axis)


def _draw_geometries(
    vis: meshcat.Visualizer,
    viz: MeshcatVisualizer,
    model: pin.Model,
    visual_model: pin.GeometryModel,
    color: RGBA | None,
    colors: Mapping[str, RGBA],
    owner: Mapping[str, str],
) -> tuple[list[str], dict[str, tuple[float, ...]]]:
    """Draw every visual geometry, in ``color`` or its instance's colour (``colors`` by
    the instance ``owner`` of its link; painted Collada meshes kept textured); their
    viewer paths and drawn colours (RGBA) by geometry name.

    Raises:
        ViewerError: a geometry could not be drawn (meshcat's warning quoted).
    """
    geometry_paths, geometry_colors = [], {}
    for go in visual_model.geometryObjects:
        link = model.frames[go.parentFrame].name
        rgba = color if color is not None else colors.get(owner.get(link, ""))
        if rgba is not None:
            go.meshColor = np.asarray(rgba, dtype=float)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            if rgba is not None and go.meshPath.lower().endswith(".dae"):
                _draw_painted_collada(
                    vis[viz.getViewerNodeName(go, pin.GeometryType.VISUAL)], go.meshPath, rgba
                )
            else:
                viz.loadViewerGeometryObject(go, pin.GeometryType.VISUAL, rgba)
        if caught:
            raise ViewerError(
                f"geometry '{go.name}' (link '{link}') could not be drawn: {caught[0].message}"
            )
        geometry_paths.append(viz.getViewerNodeName(go, pin.GeometryType.VISUAL))
        geometry_colors[go.name] = tuple(float(x) for x in go.meshColor)
    return geometry_paths, geometry_colors


def draw_robot(
    vis: meshcat.Visualizer,
    robot,
    *,
    name: str = "robot",
    color: RGBA | None = None,
    options: SceneOptions | None = None,
    material: Mapping[str, object] | None = None,
) -> RobotScene:
    """Draw ``robot`` under ``/meshcat/modarm/<name>`` and pose it at ``q = neutral``.

    Args:
        vis: a Meshcat visualizer (live server or an offline recorder).
        robot: the robot (``model``, ``visual_model``, ``instances``).
        name: node name of this drawing (``robot``; ``ghost`` for the reference).
        color: one colour for every link (e.g. :data:`GHOST_COLOR`); ``None``
            paints each instance in its colour (:func:`instance_colors`) and keeps
            the URDF colour of links that belong to no instance.
        options: frames and joint axes (default: neither).
        material: three.js material properties set on every geometry drawn
            (e.g. :data:`GHOST_MATERIAL`).

    Raises:
        ViewerError: ``robot`` has no visual geometry.
    """
    options = options or SceneOptions()
    if material:
        vis = meshcat.Visualizer.view_into(MaterialOverride(vis.window, dict(material)), vis.path)
    visual_model = robot.visual_model.copy()
    if visual_model.ngeoms == 0:
        raise ViewerError(f"robot '{getattr(robot, 'name', '?')}' has no visual geometry")
    model = robot.model
    colors = {} if color is not None else instance_colors(robot)
    owner = link_owner(robot)
    viz = MeshcatVisualizer(model, None, visual_model)
    with contextlib.redirect_stdout(io.StringIO()):
        viz.initViewer(viewer=vis)
    viz.viewerRootNodeName = f"{ROOT}/{name}"
    viz.viewerVisualGroupName = f"{ROOT}/{name}/visuals"
    geometry_paths, geometry_colors = _draw_geometries(
        vis, viz, model, visual_model, color, colors, owner
    )
    frame_paths: dict[int, str] = {}
    if options.frames:
        for fid in connector_frame_ids(model):
            path = f"{ROOT}/{name}/frames/{model.frames[fid].name}"
            vis[path].set_object(_triad(options.axis_length))
            frame_paths[fid] = path
    axis_paths: dict[int, str] = {}
    if options.joint_axes:
        for jid in range(1, model.njoints):
            if model.joints[jid].nv != 1:
                continue
            path = f"{ROOT}/{name}/axes/{model.names[jid]}"
            vis[path].set_object(_axis_line(joint_axis(model, jid), options.axis_length))
            axis_paths[jid] = path
    scene = RobotScene(
        name=name,
        model=model,
        visual_model=visual_model,
        viewer=vis,
        geometry_paths=tuple(geometry_paths),
        frame_paths=frame_paths,
        axis_paths=axis_paths,
        colors=colors,
        geometry_colors=geometry_colors,
    )
    scene.display(pin.neutral(model))
    return scene


class _Lowered:
    """A command already lowered to its dict (what ``window.send`` expects)."""

    def __init__(self, data: dict) -> None:
        self.data = data

    def lower(self) -> dict:
        return self.data


class MaterialOverride:
    """A Meshcat window that sets ``properties`` on the materials of every object sent.

    Wraps a ``ViewerWindow`` or a :class:`~modarm.viewer.html.CommandRecorder`;
    other commands pass unchanged.
    """

    def __init__(self, window, properties: dict) -> None:
        self.window = window
        self.properties = properties

    def __getattr__(self, name):
        return getattr(self.window, name)

    def send(self, command) -> None:
        data = command.lower()
        if data.get("type") == "set_object":
            for mat in data["object"].get("materials", ()):
                mat.update(self.properties)
            obj = data["object"].get("object", {})
            if "material" in obj and isinstance(obj["material"], dict):  # _meshfile_object
                obj["material"].update(self.properties)
        self.window.send(_Lowered(data))


def _draw_painted_collada(node: meshcat.Visualizer, mesh_path: str, rgba: RGBA) -> None:
    """A Collada mesh in one colour.

    Pinocchio 3's ``MeshcatVisualizer`` sends Collada files as meshcat
    ``_meshfile_object`` entries, whose material the viewer ignores (the file's own
    materials are used); a ``_meshfile_geometry`` in a ``Mesh`` takes ours.
    """
    material = mg.MeshPhongMaterial(color=_hex_color(rgba))
    if float(rgba[3]) < 1.0:
        material.transparent = True
        material.opacity = float(rgba[3])
    node.set_object(mg.Mesh(mg.DaeMeshGeometry.from_file(mesh_path), material))


def _hex_color(rgba: RGBA) -> int:
    """0xRRGGBB, truncating each channel the way Pinocchio's visualizer does."""
    return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)


def set_background(vis: meshcat.Visualizer) -> None:
    """A light grey, uniform background (the robot's colours stand out on it)."""
    vis["/Background"].set_property("top_color", list(BACKGROUND_RGB))
    vis["/Background"].set_property("bottom_color", list(BACKGROUND_RGB))


def _triad(length: float) -> mg.LineSegments:
    return mg.LineSegments(
        mg.PointsGeometry(position=length * _TRIAD_POSITIONS, color=_TRIAD_COLORS),
        mg.LineBasicMaterial(linewidth=2, vertexColors=True),
    )


def _axis_line(axis: np.ndarray, length: float) -> mg.LineSegments:
    ends = np.stack([-0.75 * length * axis, 0.75 * length * axis], axis=1).astype(np.float32)
    return mg.LineSegments(
        mg.PointsGeometry(position=ends), mg.LineBasicMaterial(color=_AXIS_COLOR)
    )
