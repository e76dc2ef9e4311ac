"""Composition: an assembly spec + the module library -> one URDF tree, its text once.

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
(:attr:`~modarm.modules.module.ModuleDef.element`); :func:`compose_urdf` copies the
instances' links and joints into one tree and writes its text once
(:attr:`modarm.assembly.robot.Robot.urdf`, for export, the viewer and MuJoCo); Pinocchio
reads the model and the visual and collision geometry from that one text (continuous
joints rewritten in the tree, the text written once more only for an assembly that has
them); the armature comes from the modules' rotor inertia, never from parsing the text
back.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from lxml import etree

from modarm.assembly.spec import AssemblySpec, InstanceSpec
from modarm.description.meshes import MeshResolver
from modarm.errors import (
    AssemblyFormatError,
    ConnectorNotFoundError,
    ConnectorReusedError,
    NoActuatedJointError,
    TwistNotAllowedError,
    UnknownInstanceError,
)
from modarm.modules.connector import Connector, check_mate, mate_problems
from modarm.modules.library import ModuleLibrary
from modarm.modules.module import ACTUATED_TYPES, ModuleDef
from modarm.plant.urdf_joints import PlantUrdf, as_revolute
from modarm.util.colors import PALETTE
from modarm.util.geometry import fmt, inverse, matrix_to_rpy, rot_x, rot_z, transform

BASE_LINK = "base_link"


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


def _mate_hint(
    library: ModuleLibrary, pmod: ModuleDef, pconn: Connector, module: ModuleDef, key: str
) -> str:
    """What would mate ``key`` (for a connector mismatch): the child module's own input
    connectors that mate it, else the library's modules with such an input; both files."""
    own = [c.name for c in module.inputs() if not mate_problems(c, pconn)]
    files = f"modules '{module.name}' ({module.source}) and '{pmod.name}' ({pmod.source})"
    if own:
        return f"{files}; connectors of '{module.name}' that mate '{key}': {', '.join(own)}"
    others = sorted(
        m.name
        for m in library.modules.values()
        if any(not mate_problems(c, pconn) for c in m.inputs())
    )
    shown = ", ".join(others[:12]) + (f" and {len(others) - 12} more" if len(others) > 12 else "")
    return (
        f"{files}; no connector of '{module.name}' mates '{key}'; modules with an input that "
        f"does: {shown or '(none in the library)'}"
    )


def compose_urdf(
    spec: AssemblySpec, library: ModuleLibrary, *, require_joint: bool = True
) -> Composition:
    """Validate the mates of ``spec`` and compose its URDF (module docstring).

    ``require_joint=False`` composes an assembly without any actuated joint too (an
    editor's first 0-DOF module: geometry only, not a robot).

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
            _check_base_twist(inst, child_conn, src)
            parent_link, parent_frame = BASE_LINK, base_frame
        else:
            pconn = _mate_parent(inst, module, child_conn, modules, used, library, src)
            parent_link, parent_frame = f"{inst.parent}_{pconn.link}", pconn.placement
        modules[inst.name] = module
        links, joints = _copy_module(robot_el, inst.name, idx, module, names_seen, rotor, src)
        t = _mate_transform(parent_frame, child_conn, inst.twist_deg)
        child_link = f"{inst.name}_{module.root_link}"
        _mount(robot_el, inst.name, parent_link, child_link, t, names_seen, src)
        instance_links[inst.name] = links
        instance_joints[inst.name] = joints

    if require_joint and not any(instance_joints.values()):
        raise NoActuatedJointError(
            "the assembly has no actuated joint; add a joint module "
            f"(joint modules: {', '.join(sorted(m for m, d in library.modules.items() if d.dof))})",
            source=src,
        )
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


def _check_base_twist(inst: InstanceSpec, child_conn: Connector, src: str | None) -> None:
    """The first instance's twist [deg] on the base is one its input connector allows.

    Raises:
        TwistNotAllowedError: it is not.
    """
    allowed = child_conn.twists_deg
    if not any(abs((inst.twist_deg - a + 180) % 360 - 180) < 1e-6 for a in allowed):
        raise TwistNotAllowedError(
            inst.twist_deg, allowed, instance=inst.name, connector=child_conn.name, source=src
        )


def _mate_parent(
    inst: InstanceSpec,
    module: ModuleDef,
    child_conn: Connector,
    modules: Mapping[str, ModuleDef],
    used: dict[str, str],
    library: ModuleLibrary,
    src: str | None,
) -> Connector:
    """The parent's output connector that ``inst`` mates, checked (an earlier instance, a
    free connector, a mate the two connectors allow); marks it used.

    Raises:
        UnknownInstanceError, ConnectorNotFoundError, ConnectorReusedError,
        ConnectorMismatchError, TwistNotAllowedError.
    """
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
        hint=functools.partial(_mate_hint, library, pmod, pconn, module, key),
    )
    return pconn


def _copy_module(
    robot_el: etree._Element,
    name: str,
    idx: int,
    module: ModuleDef,
    names_seen: dict[str, str],
    rotor: dict[str, float],
    src: str | None,
) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Append copies of ``module``'s links and joints, renamed ``<name>_<element>``, to
    ``robot_el``; ``idx`` picks the links' colour; the actuated joints' rotor inertia
    [kg.m^2] goes into ``rotor``. Returns the link names and actuated joint names.

    Raises:
        AssemblyFormatError: a renamed element clashes with another instance's.
    """
    rename = {lk: f"{name}_{lk}" for lk in module.links}
    links, joints = [], []
    for held in module.element:
        if held.tag not in ("link", "joint"):
            continue
        el = copy.deepcopy(held)  # the library's tree stays as parsed
        new = f"{name}_{el.get('name')}"
        if new in names_seen:
            raise AssemblyFormatError(
                f"name '{new}' of instance '{name}' clashes with one of instance "
                f"'{names_seen[new]}'; rename an instance",
                source=src,
            )
        names_seen[new] = name
        el.set("name", new)
        if el.tag == "link":
            links.append(new)
            _paint_link(el, name, PALETTE[idx % len(PALETTE)])
            _resolve_meshes(el, module)
        else:
            for end in ("parent", "child"):
                e = el.find(end)
                e.set("link", rename[e.get("link")])
            if el.get("type") in ACTUATED_TYPES:
                joints.append(new)
                orig = new[len(name) + 1 :]
                if orig in module.rotor_inertia:
                    rotor[new] = module.rotor_inertia[orig]
        robot_el.append(el)
    return tuple(links), tuple(joints)


def _mount(
    robot_el: etree._Element,
    name: str,
    parent_link: str,
    child_link: str,
    t: np.ndarray,
    names_seen: dict[str, str],
    src: str | None,
) -> None:
    """Append the fixed joint ``<name>_mount`` placing ``child_link`` at ``t`` (4x4) in
    ``parent_link``.

    Raises:
        AssemblyFormatError: its name clashes with another instance's element.
    """
    mount_name = f"{name}_mount"
    if mount_name in names_seen:
        raise AssemblyFormatError(f"name '{mount_name}' clashes; rename an instance", source=src)
    names_seen[mount_name] = name
    mount = etree.SubElement(robot_el, "joint", name=mount_name, type="fixed")
    _placement_xml(mount, t)
    etree.SubElement(mount, "parent", link=parent_link)
    etree.SubElement(mount, "child", link=child_link)


def _paint_link(link: etree._Element, name: str, rgba) -> None:
    """Give each visual of ``link`` its own material ``<name>_color_<k>`` of colour ``rgba``
    (the module's materials replaced)."""
    for k, vis in enumerate(link.findall("visual")):
        for mat in vis.findall("material"):
            vis.remove(mat)
        color_el = etree.SubElement(vis, "material", name=f"{name}_color_{k}")
        etree.SubElement(color_el, "color", rgba=fmt(rgba))


def _resolve_meshes(link: etree._Element, module: ModuleDef) -> None:
    """Resolve ``link``'s mesh file names relative to the module's own file (the first
    candidate, or the name as written, where none is found)."""
    meshes = MeshResolver(base_dir=module.source.parent.resolve())
    for mesh in link.iter("mesh"):
        fname = mesh.get("filename")
        found = meshes.resolve(fname) or (meshes.candidates(fname) or [fname])[0]
        mesh.set("filename", str(found))


def _urdf_text(robot_el: etree._Element) -> str:
    return etree.tostring(
        robot_el, pretty_print=True, xml_declaration=True, encoding="utf-8"
    ).decode()
