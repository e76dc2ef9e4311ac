"""Assembly files: which module instances, mated how.

An assembly file is YAML (read with ``yaml.safe_load``)::

    name: paper_a
    description: The paper's configuration a (parallel axes)
    library: [../mylab, shipped]     # optional: module folders, relative to this file
    gravity: [0, 0, -9.8]            # world frame [m/s^2]
    base:
      xyz: [0, 0, 0]                 # [m]
      rpy_deg: [-90, 0, 0]           # URDF roll-pitch-yaw [deg]
    chain:
      - name: j1
        module: paper_joint
        mount: {connector: input, twist_deg: 0}           # the first instance sits on the base
      - name: l1
        module: paper_link
        mate: {to: j1.output, connector: proximal_side, twist_deg: 90}

Every instance after the first must ``mate`` a connector of its own to a free
connector of an earlier instance. The twist [deg] rotates the child about the
connector axis and must be one of the orientations both interfaces allow.

``library`` (optional) names the module folders the assembly is built from: one
folder or a list, each relative to the assembly file's folder, ``shipped`` for the
shipped library (an imported kit says ``library: .``); without it the default path is
used (``MODARM_MODULES``, then the shipped library). ``--modules`` folders are searched
first. The search path is :mod:`modarm.modules.search_path`'s.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import yaml

from modarm.errors import (
    AssemblyFormatError,
    DanglingModuleError,
    DuplicateInstanceError,
    ModarmError,
)
from modarm.modules.search_path import library_entries

_TOP_KEYS = {"name", "description", "library", "gravity", "base", "chain"}
_BASE_KEYS = {"xyz", "rpy_deg"}
_INST_KEYS = {"name", "module", "mount", "mate"}
_MOUNT_KEYS = {"connector", "twist_deg"}
_MATE_KEYS = {"to", "connector", "twist_deg"}


@dataclass(frozen=True)
class Pose:
    """A rigid placement: translation ``xyz`` [m] and URDF ``rpy`` [rad]."""

    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("xyz", "rpy"):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(x) for x in v):
                raise AssemblyFormatError(f"pose {name} must be 3 finite numbers, got {v}")


@dataclass(frozen=True)
class InstanceSpec:
    """One module instance of an assembly.

    Attributes:
        name: instance name, unique in the assembly (prefixes its URDF names).
        module: module name in the library.
        connector: this instance's connector that faces the parent (or the base).
        parent: earlier instance it mates to; None for the first (mounted on the base).
        parent_connector: the parent's connector it mates to (None for the first).
        twist_deg: mounting angle about the connector axis [deg].
    """

    name: str
    module: str
    connector: str
    parent: str | None = None
    parent_connector: str | None = None
    twist_deg: float = 0.0


@dataclass(frozen=True)
class AssemblySpec:
    """A whole assembly: base pose, gravity and the module instances in order."""

    name: str
    instances: tuple[InstanceSpec, ...]
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    base: Pose = Pose()
    description: str = ""
    source: str | None = None
    library: tuple[str, ...] | None = None
    """The ``library:`` entries as written (one folder given as text becomes a 1-tuple)."""

    def library_path(self, modules=()):
        """The :class:`~modarm.modules.search_path.SearchPath` of this assembly: the
        ``modules`` folders (``--modules``), then its ``library:`` entries (relative to the
        file), or without them the default path."""
        from modarm.modules.search_path import search_path

        return search_path(modules=modules, library=self.library, source=self.source)

    def library_dir(self) -> Path | None:
        """The first ``library`` folder resolved against the assembly file's folder (None: no
        ``library:`` key)."""
        if self.library is None:
            return None
        return self.library_path().folders[0].path

    def __post_init__(self) -> None:
        if isinstance(self.library, str):
            object.__setattr__(self, "library", (self.library,))
        if not self.instances:
            raise AssemblyFormatError("the chain is empty", source=self.source)
        seen: set[str] = set()
        for i, inst in enumerate(self.instances):
            if inst.name in seen:
                raise DuplicateInstanceError(inst.name, source=self.source)
            seen.add(inst.name)
            if i > 0 and inst.parent is None:
                raise DanglingModuleError(
                    inst.name,
                    source=self.source,
                    hint="give it 'mate: {to: <instance>.<connector>, connector: <own connector>}'",
                )
        if len(self.gravity) != 3 or not all(math.isfinite(g) for g in self.gravity):
            raise AssemblyFormatError(
                f"gravity must be 3 finite numbers, got {self.gravity}", source=self.source
            )

    def digest(self) -> str:
        """sha256 of the canonical YAML of this spec (independent of file formatting)."""
        return hashlib.sha256(dump_assembly(self).encode()).hexdigest()


# --- YAML ------------------------------------------------------------------------------------


def _err(msg: str, source: str | None) -> AssemblyFormatError:
    return AssemblyFormatError(msg, source=source)


def _check_keys(d: dict, allowed: set[str], where: str, source: str | None) -> None:
    extra = set(map(str, d)) - allowed
    if extra:
        raise _err(
            f"{where}: unknown key(s) {sorted(extra)}; valid keys: {sorted(allowed)}", source
        )


def _mapping(x: object, where: str, source: str | None) -> dict:
    if not isinstance(x, dict):
        raise _err(f"{where} must be a mapping, got {type(x).__name__}", source)
    return x


def _name(x: object, where: str, source: str | None) -> str:
    if not isinstance(x, str) or not x or not x.replace("_", "").replace("-", "").isalnum():
        raise _err(
            f"{where} must be a non-empty name of letters, digits, '_' or '-', got {x!r}", source
        )
    if "__" in x:
        raise _err(f"{where} must not contain '__', got {x!r}", source)
    return x


def _number(x: object, where: str, source: str | None) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        raise _err(f"{where} must be a finite number, got {x!r}", source)
    return float(x)


def _triple(x: object, where: str, source: str | None) -> tuple[float, float, float]:
    if not isinstance(x, list | tuple) or len(x) != 3:
        raise _err(f"{where} must be a list of 3 numbers, got {x!r}", source)
    return tuple(_number(v, where, source) for v in x)  # type: ignore[return-value]


def parse_assembly(text: str, *, source: str | None = None) -> AssemblySpec:
    """Parse assembly YAML text into an :class:`AssemblySpec` (schema checked, not mates).

    Raises:
        AssemblyFormatError: malformed YAML (with its line number) or schema violations.
        DuplicateInstanceError, DanglingModuleError.
    """
    data = _mapping(_load_yaml(text, source), "the file", source)
    _check_keys(data, _TOP_KEYS, "top level", source)
    for key in ("name", "chain"):
        if key not in data:
            raise _err(f"missing key '{key}'", source)
    name = _name(data["name"], "name", source)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _err("description must be text", source)
    library = library_entries(data.get("library"), lambda msg: _err(msg, source))
    gravity = _triple(data.get("gravity", [0.0, 0.0, -9.81]), "gravity", source)
    base = _base_pose(data.get("base", {}) or {}, source)
    chain = data["chain"]
    if not isinstance(chain, list) or not chain:
        raise _err("chain must be a non-empty list of module instances", source)
    instances = tuple(_instance(i, item, source) for i, item in enumerate(chain))
    return AssemblySpec(
        name=name,
        instances=instances,
        gravity=gravity,
        base=base,
        description=description,
        source=source,
        library=library,
    )


def _load_yaml(text: str, source: str | None) -> object:
    """The YAML document of ``text``.

    Raises:
        AssemblyFormatError: malformed YAML, with its line when YAML knows it.
    """
    try:
        return yaml.safe_load(text)
    except yaml.MarkedYAMLError as err:
        line = err.problem_mark.line + 1 if err.problem_mark is not None else None
        raise AssemblyFormatError(
            f"malformed YAML: {err.problem}", source=source, line=line
        ) from err
    except yaml.YAMLError as err:
        raise AssemblyFormatError(f"malformed YAML: {err}", source=source) from err


def _base_pose(value: object, source: str | None) -> Pose:
    """The ``base:`` mapping as a :class:`Pose` (xyz [m], rpy from ``rpy_deg`` [deg])."""
    base_d = _mapping(value, "base", source)
    _check_keys(base_d, _BASE_KEYS, "base", source)
    return Pose(
        xyz=_triple(base_d.get("xyz", [0, 0, 0]), "base.xyz", source),
        rpy=tuple(
            math.radians(v)
            for v in _triple(base_d.get("rpy_deg", [0, 0, 0]), "base.rpy_deg", source)
        ),
    )


def _instance(i: int, item: object, source: str | None) -> InstanceSpec:
    """Entry ``i`` of the chain: the first one mounted on the base, every other mated.

    Raises:
        AssemblyFormatError: a key missing or unknown, a mount or mate where it does not
            belong, a malformed mate; DanglingModuleError: a later instance without a mate.
    """
    where = f"chain[{i}]"
    item = _mapping(item, where, source)
    _check_keys(item, _INST_KEYS, where, source)
    for key in ("name", "module"):
        if key not in item:
            raise _err(f"{where}: missing key '{key}'", source)
    iname = _name(item["name"], f"{where}.name", source)
    module = _name(item["module"], f"{where}.module", source)
    if i == 0:
        if "mate" in item:
            raise _err(
                f"instance '{iname}': the first instance has 'mount' (on the base), not 'mate'",
                source,
            )
        mount = _mapping(item.get("mount", {}) or {}, f"{where}.mount", source)
        _check_keys(mount, _MOUNT_KEYS, f"{where}.mount", source)
        return InstanceSpec(
            name=iname,
            module=module,
            connector=_name(mount.get("connector", "input"), f"{where}.mount.connector", source),
            twist_deg=_number(mount.get("twist_deg", 0.0), f"{where}.mount.twist_deg", source),
        )
    if "mount" in item:
        raise _err(
            f"instance '{iname}': only the first instance is mounted on the base; use 'mate'",
            source,
        )
    if "mate" not in item:
        raise DanglingModuleError(
            iname,
            source=source,
            hint="give it 'mate: {to: <instance>.<connector>, connector: <own connector>}'",
        )
    return _mated(iname, module, item["mate"], where, source)


def _mated(iname: str, module: str, value: object, where: str, source: str | None) -> InstanceSpec:
    """Instance ``iname`` of ``module`` mated by its ``mate:`` mapping ``value``
    (``to: <instance>.<connector>``, its own ``connector``, ``twist_deg``)."""
    mate = _mapping(value, f"{where}.mate", source)
    _check_keys(mate, _MATE_KEYS, f"{where}.mate", source)
    to = mate.get("to")
    if not isinstance(to, str) or to.count(".") != 1:
        raise _err(
            f"instance '{iname}': mate.to must be '<instance>.<connector>', got {to!r}", source
        )
    parent, pconn = to.split(".")
    if "connector" not in mate:
        raise _err(f"instance '{iname}': mate needs 'connector' (its own connector)", source)
    return InstanceSpec(
        name=iname,
        module=module,
        connector=_name(mate["connector"], f"{where}.mate.connector", source),
        parent=_name(parent, f"{where}.mate.to", source),
        parent_connector=_name(pconn, f"{where}.mate.to", source),
        twist_deg=_number(mate.get("twist_deg", 0.0), f"{where}.mate.twist_deg", source),
    )


def load_assembly(path: str | Path) -> AssemblySpec:
    """Read and parse an assembly file (see :func:`parse_assembly`)."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise AssemblyFormatError(f"cannot read: {err.strerror}", source=str(path)) from err
    except UnicodeDecodeError as err:
        raise AssemblyFormatError("not UTF-8 text", source=str(path)) from err
    try:
        return parse_assembly(text, source=str(path))
    except ModarmError as err:
        from modarm.util.yaml_lines import add_line

        add_line(err, text)
        raise


def dump_assembly(spec: AssemblySpec) -> str:
    """The YAML text of ``spec``; ``parse_assembly(dump_assembly(s))`` equals ``s``."""
    chain = []
    for i, inst in enumerate(spec.instances):
        item: dict = {"name": inst.name, "module": inst.module}
        if i == 0:
            item["mount"] = {"connector": inst.connector, "twist_deg": inst.twist_deg}
        else:
            item["mate"] = {
                "to": f"{inst.parent}.{inst.parent_connector}",
                "connector": inst.connector,
                "twist_deg": inst.twist_deg,
            }
        chain.append(item)
    data: dict = {"name": spec.name, "description": spec.description}
    if spec.library is not None:
        data["library"] = spec.library[0] if len(spec.library) == 1 else list(spec.library)
    data |= {
        "gravity": list(spec.gravity),
        "base": {"xyz": list(spec.base.xyz), "rpy_deg": [math.degrees(r) for r in spec.base.rpy]},
        "chain": chain,
    }
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
