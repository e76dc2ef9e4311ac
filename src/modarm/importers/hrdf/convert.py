"""HRDF kits -> modarm modules + assemblies, planned in memory and written atomically.

:func:`plan_kit` is pure (a :class:`KitImport` to inspect); :func:`check_kit` parses each
planned module with modarm's own parser and names the HRDF element of a module modarm
rejects; :func:`import_hrdf` writes one or several kits into one folder through
:func:`modarm.importers.output.write_import` (built in a temporary folder, every module
parsed and every assembly built, then renamed into place: a failure writes nothing).

Instance names follow HEBI's URDF generator: actuators ``J1 .. Jn``, links ``link_1 ..``,
brackets ``bracket_1 ..``, rigid bodies ``rigid_body_1 ..``, the end effector
``end_effector_1``. The base pose is the ``<robot trans rot>`` frame; gravity is
-9.81 m/s^2 along z (HEBI's URDF has none; HEBI's reference data use this).
"""

from __future__ import annotations

import re
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from modarm.assembly.spec import AssemblySpec, InstanceSpec, Pose
from modarm.errors import ModarmError
from modarm.importers.hrdf import catalogue as cat
from modarm.importers.hrdf.errors import HrdfError, HrdfValueError
from modarm.importers.hrdf.kit import Actuator, Bracket, Element, Kit, Link, read_kit
from modarm.importers.hrdf.parts import build_module
from modarm.importers.module_writer import ModuleSpec, module_urdf
from modarm.importers.output import ImportResult, write_import
from modarm.modules.parse import parse_module

GRAVITY = (0.0, 0.0, -9.81)
"""World gravity of an imported kit [m/s^2]."""

NOTICE_FILE = "IMPORTED.md"


@dataclass(frozen=True)
class KitImport:
    """What importing one kit writes.

    Attributes:
        kit: the HRDF read.
        modules: module specs by name (each once, however often the kit uses it).
        instances: (instance name, element, module name) in chain order.
        assembly: the assembly spec.
    """

    kit: Kit
    modules: dict[str, ModuleSpec]
    instances: tuple[tuple[str, Element, str], ...]
    assembly: AssemblySpec


def _prefix(el: Element) -> str:
    if isinstance(el, Actuator):
        return "J"
    if isinstance(el, Link):
        return "link_"
    if isinstance(el, Bracket):
        return "bracket_"
    return "end_effector_" if el.end_effector else "rigid_body_"


def assembly_name(stem: str) -> str:
    """A valid assembly name from a file stem (letters, digits, '_' and '-')."""
    name = re.sub(r"[^A-Za-z0-9_-]", "_", stem)
    return re.sub(r"_{2,}", "_", name).strip("_") or "hebi_kit"


def plan_kit(kit: Kit, *, name: str | None = None) -> KitImport:
    """The modules and assembly of ``kit`` (nothing written)."""
    modules: dict[str, ModuleSpec] = {}
    counts: dict[str, int] = {}
    rows: list[tuple[str, Element, str]] = []
    ports: list[tuple[dict, dict]] = []
    instances: list[InstanceSpec] = []
    for k, el in enumerate(kit.elements):
        spec, ins, outs = build_module(el)
        modules.setdefault(spec.name, spec)
        prefix = _prefix(el)
        counts[prefix] = counts.get(prefix, 0) + 1
        iname = f"{prefix}{counts[prefix]}"
        if k == 0:
            instances.append(InstanceSpec(iname, spec.name, next(iter(ins.values()))))
        else:
            parent_outs = ports[-1][1]
            # read_kit checked that the two elements have a mating pair of ports
            pport, cport = next((o, i) for o in parent_outs for i in ins if o.mates(i))
            instances.append(
                InstanceSpec(iname, spec.name, ins[cport], rows[-1][0], parent_outs[pport], 0.0)
            )
        rows.append((iname, el, spec.name))
        ports.append((ins, outs))
    assembly = AssemblySpec(
        name=name or assembly_name(kit.name),
        instances=tuple(instances),
        gravity=GRAVITY,
        base=Pose(kit.base_xyz, kit.base_rpy),
        description=kit.description or f"HEBI kit {kit.name} (imported from HRDF {kit.version})",
        source=str(kit.source),
    )
    return KitImport(kit, modules, tuple(rows), assembly)


def check_kit(plan: KitImport) -> None:
    """Parse every module of ``plan`` with modarm's parser (in a throwaway folder).

    Raises:
        HrdfValueError: naming the HRDF element whose module modarm rejects.
    """
    with tempfile.TemporaryDirectory(prefix="modarm-hrdf-") as tmp:
        for _iname, el, mname in plan.instances:
            path = Path(tmp) / f"{mname}.urdf"
            path.write_text(module_urdf(plan.modules[mname]))
            try:
                parse_module(path, library=Path(tmp))
            except ModarmError as err:
                raise HrdfValueError(
                    f"modarm rejects its module '{mname}': {err}".replace(f"{path}: ", ""),
                    source=str(plan.kit.source),
                    element=el.where,
                ) from err


def notice(plans: Sequence[KitImport]) -> str:
    """The attribution written beside the modules."""
    kits = ", ".join(f"{p.kit.source.name} (HRDF {p.kit.version})" for p in plans)
    lines = [
        f"# HEBI kits imported by `modarm import hrdf`: {kits}",
        "",
        "Part data (masses, centres of mass, inertias, limits, frames) are those of HEBI",
        "Robotics' ROS description `hebi_description` (commit 49ee000, Apache License 2.0,",
        "copyright HEBI Robotics). Where HEBI's C++ API differs from that URDF, modarm follows",
        "the URDF:",
        "",
        *(f"- {d}" for d in cat.URDF_OVER_API),
        "",
        "Visual shapes are plain primitives, not HEBI's meshes.",
    ]
    return "\n".join(lines) + "\n"


def import_hrdf(
    paths: str | Path | Sequence[str | Path],
    out_dir: str | Path,
    *,
    names: Sequence[str] | None = None,
    force: bool = False,
) -> tuple[list[KitImport], ImportResult]:
    """Read one or several HRDF kits and write their modules and assemblies into ``out_dir``.

    Args:
        paths: the HRDF files.
        out_dir: the output folder (must not exist or be empty unless ``force``).
        names: assembly names (default: each file's stem).
        force: replace a non-empty ``out_dir``.

    Raises:
        HrdfError subclasses (bad input, naming file and element), ImportOutputError.
    """
    paths = [paths] if isinstance(paths, str | Path) else list(paths)
    if names is not None and len(names) != len(paths):
        raise HrdfError(f"{len(names)} names for {len(paths)} kits", source=str(out_dir))
    plans = [
        plan_kit(read_kit(p), name=None if names is None else names[k]) for k, p in enumerate(paths)
    ]
    modules: dict[str, ModuleSpec] = {}
    seen: dict[str, Path] = {}
    for plan in plans:
        check_kit(plan)
        aname = plan.assembly.name
        if aname in seen:
            raise HrdfError(
                f"two kits give the assembly name '{aname}' (also {seen[aname]}); use --name",
                source=str(plan.kit.source),
            )
        seen[aname] = plan.kit.source
        modules.update(plan.modules)
    result = write_import(
        out_dir,
        list(modules.values()),
        texts={NOTICE_FILE: notice(plans)},
        assemblies=[p.assembly for p in plans],
        force=force,
    )
    return plans, result
