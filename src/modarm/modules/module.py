"""A module of the library, parsed and validated (:func:`modarm.modules.parse.parse_module`)."""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lxml import etree

from modarm.modules.connector import Connector

ACTUATED_TYPES = ("revolute", "continuous", "prismatic")


class ModuleKind(enum.Enum):
    """What a module is."""

    JOINT = "joint"
    LINK = "link"
    TOOL = "tool"
    ADAPTER = "adapter"


@dataclass(frozen=True)
class ModuleDef:
    """One module of the library, parsed and validated.

    Attributes:
        name: module name (the file stem and the ``<robot name>``).
        kind: see :class:`ModuleKind`.
        description: one line of text.
        source: the module file.
        element: the module's parsed ``<robot>`` with modarm elements removed (read-only:
            the assembly copies its links and joints; :attr:`urdf` is its text).
        root_link: the link that mates to the parent.
        links: link names in file order.
        actuated_joints: names of revolute/continuous/prismatic joints.
        mass: total mass [kg].
        rotor_inertia: reflected rotor inertia per actuated joint [kg.m^2].
        connectors: connectors by name.
    """

    name: str
    kind: ModuleKind
    description: str
    source: Path
    element: etree._Element = field(compare=False, repr=False)
    root_link: str
    links: tuple[str, ...]
    actuated_joints: tuple[str, ...]
    mass: float
    rotor_inertia: Mapping[str, float] = field(default_factory=dict)
    connectors: Mapping[str, Connector] = field(default_factory=dict)

    @property
    def dof(self) -> int:
        """Number of actuated joints."""
        return len(self.actuated_joints)

    @property
    def urdf(self) -> str:
        """The module's URDF text with modarm elements removed."""
        return etree.tostring(self.element, encoding="unicode")

    def inputs(self) -> list[Connector]:
        """Connectors that can face the parent."""
        return [c for c in self.connectors.values() if c.is_input]

    def outputs(self) -> list[Connector]:
        """Connectors that can carry a child."""
        return [c for c in self.connectors.values() if c.is_output]
