"""Shared fixtures: the shipped assemblies, built once per test session."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pytest

from modarm.util.paths import ASSEMBLIES_DIR

ASSEMBLY_FILES = sorted(ASSEMBLIES_DIR.glob("*.yaml"))
ASSEMBLY_IDS = [p.stem for p in ASSEMBLY_FILES]


@cache
def shipped_robot(stem: str):
    """The built robot of ``assemblies/<stem>.yaml`` (cached; treat as read-only)."""
    from modarm.assembly.robot import load_robot

    return load_robot(ASSEMBLIES_DIR / f"{stem}.yaml")


def example_case(name: str):
    """The default case (reference, q(0)) of the example-robot-data arm ``name``."""
    from modarm.assembly.example_robots import load_example_robot
    from modarm.sim.experiments import default_case

    return default_case(load_example_robot(name))


@pytest.fixture(params=ASSEMBLY_IDS)
def any_shipped_robot(request):
    """Each shipped assembly in turn."""
    return shipped_robot(request.param)


@pytest.fixture
def assemblies_dir() -> Path:
    return ASSEMBLIES_DIR
