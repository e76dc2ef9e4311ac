"""Composition: an assembly spec + the module library -> one URDF and its Pinocchio models.

Each mate places the child's root link in its parent link's frame by

    T_parent_child = T_parent_pc · Rz(twist) · Rx(pi) · T_child_cc^-1

where ``T_parent_pc`` is the parent connector frame, ``T_child_cc`` the child
connector frame (both with z along the outward normal of the mating face), and
``Rx(pi)`` turns the child face to meet the parent face. The first instance is
mated in the same way to the base frame (the assembly's base pose).

Names in the composed URDF are ``<instance>_<name>`` (links, joints), mounts are
fixed joints ``<instance>_mount``, connectors become Pinocchio frames
``<instance>_<connector>_connector``.

Data path, each step once: the library holds every module parsed
(:attr:`~modarm.modules.library.ModuleDef.element`); :func:`compose_urdf` copies the
instances' links and joints into one tree and writes its text once (:attr:`Robot.urdf`,
for export, the viewer and MuJoCo); Pinocchio reads the model and the visual and
collision geometry from that one text (continuous joints rewritten in the tree, the text
written once more only for an assembly that has them); the armature comes from the
modules' rotor inertia, never from parsing the text back.
"""

from __future__ import annotations

import copy
import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pinocchio as pin
from lxml import etree

from modarm.assembly.spec import AssemblySpec, load_assembly
from modarm.errors import (
    AssemblyError,
    AssemblyFormatError,
    ConnectorNotFoundError,
    ConnectorReusedError,
    DanglingModuleError,
    ModuleFormatError,
    ModuleLibraryError,
    NoActuatedJointError,
    TwistNotAllowedError,
    UnknownInstanceError,
)
from modarm.modules.library import ACTUATED_TYPES, Connector, ModuleDef, ModuleLibrary, check_mate
from modarm.plant.plant import Plant
from modarm.plant.urdf_joints import PlantUrdf, as_revolute, build_model, read_urdf
from modarm.util.geometry import fmt, inverse, matrix_to_rpy, rot_x, rot_z, transform

BASE_LINK = "base_link"
#: Connector type of a tool flange (CoBRA's ``eef``): preferred as the tool frame.
TOOL_CONNECTOR_TYPE = "eef"

#: Distinct instance colours (r, g, b, a), cycled (Tableau 10).
PALETTE: tuple[tuple[float, float, float, float], ...] = (
    (0.122, 0.467, 0.706, 1.0),
    (1.000, 0.498, 0.055, 1.0),
    (0.173, 0.627, 0.173, 1.0),
    (0.839, 0.153, 0.157, 1.0),
    (0.580, 0.404, 0.741, 1.0),
    (0.549, 0.337, 0.294, 1.0),
    (0.890, 0.467, 0.761, 1.0),
    (0.498, 0.498, 0.498, 1.0),
    (0.737, 0.741, 0.133, 1.0),
    (0.090, 0.745, 0.812, 1.0),
)


@dataclass(frozen=True)
class InstanceInfo:
    """A module instance in a built robot.

    Attributes:
        name: instance name.
        module: module name.
        color: display colour (r, g, b, a) in [0, 1].
        links: the instance's link names in the composed URDF.
        joints: the instance's actuated joint names in the composed URDF.
    """

    name: str
    module: str
    color: tuple[float, float, float, float]
    links: tuple[str, ...]
    joints: tuple[str, ...] = ()


@dataclass(frozen=True)
class Robot:
    """A composed robot: URDF text, Pinocchio models and the plant.

    Treat ``model`` as read-only: the plant and the geometry models refer to it.
    """

    name: str
    urdf: str
    model: pin.Model
    visual_model: pin.GeometryModel
    collision_model: pin.GeometryModel
    plant: Plant
    instances: tuple[InstanceInfo, ...]
    tool_frame: str
    mesh_dir: Path
    source: Path | None = None
    source_sha256: str | None = None
    spec: AssemblySpec | None = field(default=None, compare=False)

    @property
    def dof(self) -> int:
        """Number of actuated joints."""
        return self.model.nv

    def joint_axes_world(self, q: object | None = None) -> list[np.ndarray]:
        """Each joint's axis in the world frame at configuration q (default zero), (3,) each."""
        q = np.zeros(self.model.nq) if q is None else np.asarray(q, dtype=float)
        data = self.model.createData()
        pin.forwardKinematics(self.model, data, q)
        axes = []
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            local = _joint_axis(joint)
            axes.append(data.oMi[j].rotation @ local)
        return axes


def _joint_axis(joint: pin.JointModel) -> np.ndarray:
    short = joint.shortname()
    if short.endswith(("RX", "PX")):
        return np.array([1.0, 0.0, 0.0])
    if short.endswith(("RY", "PY")):
        return np.array([0.0, 1.0, 0.0])
    if short.endswith(("RZ", "PZ")):
        return np.array([0.0, 0.0, 1.0])
    return np.asarray(joint.extract().axis, dtype=float).copy()


def _placement_xml(parent: etree._Element, t: np.ndarray) -> None:
    etree.SubElement(parent, "origin", xyz=fmt(t[:3, 3]), rpy=fmt(matrix_to_rpy(t[:3, :3])))


def _mate_transform(parent_frame: np.ndarray, child: Connector, twist_deg: float) -> np.ndarray:
    return parent_frame @ rot_z(math.radians(twist_deg)) @ rot_x(math.pi) @ inverse(child.placement)


def _find_connector(
    module: ModuleDef, name: str, *, instance: str, want_input: bool, source: str | None
) -> Connector:
    pool = module.inputs() if want_input else module.outputs()
    by_name = {c.name: c for c in pool}
    if name not in by_name:
        raise ConnectorNotFoundError(
            instance,
            module.name,
            name,
            by_name,
            source=source,
            role="input connector" if want_input else "output connector",
        )
    return by_name[name]


@dataclass(frozen=True)
class Composition:
    """An assembly composed into one URDF tree (:func:`compose_urdf`).

    Attributes:
        urdf: the composed URDF text, written once (export, viewer, MuJoCo).
        plant_urdf: what Pinocchio reads: ``urdf`` itself (the same object) unless the
            assembly has continuous joints, and the modules' rotor inertia per joint.
        modules: the module of each instance, by instance name.
        links: each instance's link names in the composed URDF.
        joints: each instance's actuated joint names in the composed URDF.
        used: mated parent connectors ``'<instance>.<connector>'`` -> child instance.
    """

    urdf: str
    plant_urdf: PlantUrdf
    modules: Mapping[str, ModuleDef]
    links: Mapping[str, tuple[str, ...]]
    joints: Mapping[str, tuple[str, ...]]
    used: Mapping[str, str]


def compose_urdf(spec: AssemblySpec, library: ModuleLibrary) -> Composition:
    """Validate the mates of ``spec`` and compose its URDF (module docstring).

    Raises:
        UnknownModuleError, UnknownInstanceError, ConnectorNotFoundError,
        ConnectorMismatchError, ConnectorReusedError, TwistNotAllowedError,
        NoActuatedJointError, AssemblyFormatError.
    """
    src = spec.source
    modules: dict[str, ModuleDef] = {}
    used: dict[str, str] = {}
    robot_el = etree.Element("robot", name=spec.name)
    etree.SubElement(robot_el, "link", name=BASE_LINK)
    base_frame = transform(spec.base.xyz, spec.base.rpy)
    instance_links: dict[str, tuple[str, ...]] = {}
    instance_joints: dict[str, tuple[str, ...]] = {}
    names_seen: dict[str, str] = {BASE_LINK: "(base)"}
    rotor: dict[str, float] = {}

    for idx, inst in enumerate(spec.instances):
        module = library.get(inst.module, source=src, instance=inst.name)
        child_conn = _find_connector(
            module, inst.connector, instance=inst.name, want_input=True, source=src
        )
        if inst.parent is None:
            allowed = child_conn.twists_deg
            if not any(abs((inst.twist_deg - a + 180) % 360 - 180) < 1e-6 for a in allowed):
                raise TwistNotAllowedError(
                    inst.twist_deg,
                    allowed,
                    instance=inst.name,
                    connector=child_conn.name,
                    source=src,
                )
            parent_link = BASE_LINK
            parent_frame = base_frame
        else:
            if inst.parent not in modules:
                raise UnknownInstanceError(inst.name, inst.parent, modules, source=src)
            pmod = modules[inst.parent]
            pconn = _find_connector(
                pmod, inst.parent_connector, instance=inst.parent, want_input=False, source=src
            )
            key = f"{inst.parent}.{pconn.name}"
            if key in used:
                raise ConnectorReusedError(key, used[key], inst.name, source=src)
            used[key] = inst.name
            check_mate(
                pconn,
                child_conn,
                inst.twist_deg,
                parent_label=key,
                child_label=f"{inst.name}.{child_conn.name}",
                source=src,
            )
            parent_link = f"{inst.parent}_{pconn.link}"
            parent_frame = pconn.placement
        modules[inst.name] = module
        t = _mate_transform(parent_frame, child_conn, inst.twist_deg)

        rename = {lk: f"{inst.name}_{lk}" for lk in module.links}
        links, joints = [], []
        for held in module.element:
            if held.tag not in ("link", "joint"):
                continue
            el = copy.deepcopy(held)  # the library's tree stays as parsed
            new = f"{inst.name}_{el.get('name')}"
            if new in names_seen:
                raise AssemblyFormatError(
                    f"name '{new}' of instance '{inst.name}' clashes with one of instance "
                    f"'{names_seen[new]}'; rename an instance",
                    source=src,
                )
            names_seen[new] = inst.name
            el.set("name", new)
            if el.tag == "link":
                links.append(new)
                for k, vis in enumerate(el.findall("visual")):
                    for mat in vis.findall("material"):
                        vis.remove(mat)
                    etree.SubElement(vis, "material", name=f"{inst.name}_color_{k}")
                    color_el = vis[-1]
                    rgba = PALETTE[idx % len(PALETTE)]
                    etree.SubElement(color_el, "color", rgba=fmt(rgba))
                for mesh in el.iter("mesh"):
                    mesh.set(
                        "filename", str((module.source.parent / mesh.get("filename")).resolve())
                    )
            else:
                for end in ("parent", "child"):
                    e = el.find(end)
                    e.set("link", rename[e.get("link")])
                if el.get("type") in ACTUATED_TYPES:
                    joints.append(new)
                    orig = new[len(inst.name) + 1 :]
                    if orig in module.rotor_inertia:
                        rotor[new] = module.rotor_inertia[orig]
            robot_el.append(el)
        mount = etree.SubElement(robot_el, "joint", name=f"{inst.name}_mount", type="fixed")
        if mount.get("name") in names_seen:
            raise AssemblyFormatError(
                f"name '{mount.get('name')}' clashes; rename an instance", source=src
            )
        names_seen[mount.get("name")] = inst.name
        _placement_xml(mount, t)
        etree.SubElement(mount, "parent", link=parent_link)
        etree.SubElement(mount, "child", link=rename[module.root_link])
        instance_links[inst.name] = tuple(links)
        instance_joints[inst.name] = tuple(joints)

    if not any(instance_joints.values()):
        raise NoActuatedJointError(
            "the assembly has no actuated joint; add a joint module "
            f"(joint modules: {', '.join(sorted(m for m, d in library.modules.items() if d.dof))})",
            source=src,
        )
    if rotor:
        for jname, val in rotor.items():
            etree.SubElement(robot_el, "actuator", joint=jname, rotor_inertia=repr(float(val)))
    text = _urdf_text(robot_el)
    unlimited = as_revolute(robot_el)  # after the export text: Pinocchio's copy only
    plant_urdf = PlantUrdf(
        _urdf_text(robot_el) if unlimited else text, unlimited, MappingProxyType(rotor)
    )
    return Composition(
        urdf=text,
        plant_urdf=plant_urdf,
        modules=MappingProxyType(modules),
        links=MappingProxyType(instance_links),
        joints=MappingProxyType(instance_joints),
        used=MappingProxyType(used),
    )


def _urdf_text(robot_el: etree._Element) -> str:
    return etree.tostring(
        robot_el, pretty_print=True, xml_declaration=True, encoding="utf-8"
    ).decode()


def load_models(
    urdf: PlantUrdf,
    *,
    gravity: object,
    mesh_dirs: list[str] | None = None,
    source: str | None = None,
) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel]:
    """Pinocchio model and visual/collision geometry from one URDF text, armature applied.

    Args:
        urdf: the text Pinocchio reads and the armature (:func:`compose_urdf` for an
            assembly, :func:`modarm.plant.urdf_joints.read_urdf` for a URDF file).
        gravity: gravity vector in the world frame [m/s^2], shape (3,).
    """
    model = build_model(urdf, source=source)
    try:
        visual = pin.buildGeomFromUrdfString(
            model, urdf.text, pin.GeometryType.VISUAL, package_dirs=mesh_dirs or []
        )
        collision = pin.buildGeomFromUrdfString(
            model, urdf.text, pin.GeometryType.COLLISION, package_dirs=mesh_dirs or []
        )
    except (RuntimeError, ValueError) as err:
        raise ModuleFormatError(f"Pinocchio cannot load the URDF: {err}", source=source) from err
    model.gravity.linear = np.asarray(gravity, dtype=float)
    return model, visual, collision


def _check_moving_inertia(
    model: pin.Model, joint_owner: dict[str, str], source: str | None
) -> None:
    data = model.createData()
    m = pin.crba(model, data, pin.neutral(model))
    for j in range(1, model.njoints):
        iv = model.joints[j].idx_v
        if m[iv, iv] <= 1e-12:
            name = model.names[j]
            raise DanglingModuleError(
                joint_owner.get(name, name),
                source=source,
                hint=f"joint '{name}' moves no mass: attach a link to its output",
            )


def instance_infos(spec: AssemblySpec, comp: Composition) -> tuple[InstanceInfo, ...]:
    """The instances of ``spec`` with their colours, links and joints (``comp`` from
    :func:`compose_urdf`)."""
    return tuple(
        InstanceInfo(
            name=inst.name,
            module=inst.module,
            color=PALETTE[i % len(PALETTE)],
            links=comp.links[inst.name],
            joints=comp.joints[inst.name],
        )
        for i, inst in enumerate(spec.instances)
    )


def build_robot(
    spec: AssemblySpec, library: ModuleLibrary | None = None, *, source: Path | None = None
) -> Robot:
    """Validate ``spec`` against ``library`` and build the robot.

    Raises:
        AssemblyError subclasses for bad mates; ModuleLibraryError subclasses for bad modules.
    """
    library = library if library is not None else ModuleLibrary.load()
    comp = compose_urdf(spec, library)
    model, visual, collision = load_models(
        comp.plant_urdf,
        gravity=spec.gravity,
        mesh_dirs=[str(library.directory)],
        source=spec.source,
    )
    owner = {j: inst for inst, js in comp.joints.items() for j in js}
    _check_moving_inertia(model, owner, spec.source)

    for inst in spec.instances:
        mod: ModuleDef = comp.modules[inst.name]
        for conn in mod.connectors.values():
            link_frame = model.getFrameId(f"{inst.name}_{conn.link}")
            frame = model.frames[link_frame]
            model.addFrame(
                pin.Frame(
                    f"{inst.name}_{conn.name}_connector",
                    frame.parentJoint,
                    link_frame,
                    frame.placement * pin.SE3(conn.placement),
                    pin.FrameType.OP_FRAME,
                )
            )
    last = spec.instances[-1]
    free = [
        c for c in comp.modules[last.name].outputs() if f"{last.name}.{c.name}" not in comp.used
    ]
    free.sort(key=lambda c: (c.type != TOOL_CONNECTOR_TYPE, c.name != "tcp", c.name))
    tool = (
        f"{last.name}_{free[0].name}_connector"
        if free
        else f"{last.name}_" + comp.modules[last.name].links[-1]
    )

    instances = instance_infos(spec, comp)
    sha = None
    if source is not None and Path(source).is_file():
        sha = hashlib.sha256(Path(source).read_bytes()).hexdigest()
    return Robot(
        name=spec.name,
        urdf=comp.urdf,
        model=model,
        visual_model=visual,
        collision_model=collision,
        plant=Plant(model, name=spec.name),
        instances=instances,
        tool_frame=tool,
        mesh_dir=library.directory,
        source=Path(source) if source else None,
        source_sha256=sha,
        spec=spec,
    )


def load_robot(path: str | Path, library: ModuleLibrary | None = None) -> Robot:
    """Load an assembly file and build its robot (see :func:`build_robot`).

    The library is ``library`` if given, else the file's ``library:`` folder
    (relative to the file), else the default library.
    """
    spec = load_assembly(path)
    try:
        if library is None and spec.library is not None:
            library = ModuleLibrary.load(spec.library_dir())
        return build_robot(spec, library, source=Path(path))
    except (AssemblyError, ModuleLibraryError) as err:  # name the chain entry's line
        from modarm.util.yaml_lines import add_line

        add_line(err, Path(path).read_text())
        raise


def robot_from_urdf(
    urdf_path: str | Path,
    *,
    gravity: object = (0.0, 0.0, -9.81),
    name: str | None = None,
    mesh_dirs: list[str] | None = None,
    tool_frame: str | None = None,
) -> Robot:
    """A :class:`Robot` from any fixed-base URDF file (e.g. a modarm export or a catalogue arm).

    Each top-level link chain counts as one "instance" per actuated joint for colouring.
    """
    urdf_path = Path(urdf_path)
    try:
        text = urdf_path.read_text()
    except (OSError, UnicodeDecodeError) as err:
        raise ModuleFormatError(f"cannot read the URDF: {err}", source=str(urdf_path)) from err
    model, visual, collision = load_models(
        read_urdf(text, source=str(urdf_path)),
        gravity=gravity,
        mesh_dirs=mesh_dirs,
        source=str(urdf_path),
    )
    instances = []
    for j in range(1, model.njoints):
        links = tuple(
            f.name for f in model.frames if f.parentJoint == j and f.type == pin.FrameType.BODY
        )
        instances.append(
            InstanceInfo(
                name=model.names[j],
                module="urdf",
                color=PALETTE[(j - 1) % len(PALETTE)],
                links=links,
                joints=(model.names[j],),
            )
        )
    tool = tool_frame or model.frames[len(model.frames) - 1].name
    return Robot(
        name=name or urdf_path.stem,
        urdf=text,
        model=model,
        visual_model=visual,
        collision_model=collision,
        plant=Plant(model, name=name or urdf_path.stem),
        instances=tuple(instances),
        tool_frame=tool,
        mesh_dir=Path(mesh_dirs[0]) if mesh_dirs else urdf_path.parent,
        source=urdf_path,
        source_sha256=hashlib.sha256(urdf_path.read_bytes()).hexdigest(),
    )
