"""Regenerate the shipped HEBI kits: modules/hebi/ and assemblies/hebi_<kit>.yaml.

Imports the HEBI kits in ``tests/fixtures/hebi/`` (HEBI's HRDF files) with
``modarm import hrdf`` into ``modules/hebi/`` and moves each kit's assembly to
``assemblies/hebi_<kit>.yaml`` (built from the default library, so without a
``library:`` key). ``tests/test_hrdf_shipped.py`` checks that the shipped files are
what this writes.

Run: ``python tools/ship_hebi_kits.py``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from modarm.assembly.spec import dump_assembly, load_assembly
from modarm.cli import main
from modarm.util.atomic import write_atomic

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tests" / "fixtures" / "hebi"
KITS = ("A-2085-06", "A-2084-01")
ATTRIBUTION = """
Source: HEBI's HRDF kits A-2085-06 and A-2084-01 (tests/fixtures/hebi/, from
HebiRobotics/hebi_description and HebiRobotics/hebi-hrdf). Regenerate with
`python tools/ship_hebi_kits.py`.
"""


HEADER = (
    "# HEBI kit {kit}, imported from HEBI's HRDF by tools/ship_hebi_kits.py (modules in\n"
    "# modules/hebi/; part data HEBI Robotics hebi_description, Apache-2.0: see IMPORTED.md).\n"
)


def shipped_assembly(path: Path, kit: str) -> str:
    """The assembly text shipped under assemblies/ for an imported DIR/<name>.yaml."""
    spec = replace(load_assembly(path), library=None, source=None)
    return HEADER.format(kit=kit) + dump_assembly(spec)


def ship() -> None:
    out = ROOT / "modules" / "hebi"
    args = ["import", "hrdf", *(str(FIXTURES / f"{k}.hrdf") for k in KITS), "-o", str(out)]
    for k in KITS:
        args += ["--name", f"hebi_{k}"]
    code = main([*args, "--force"])
    if code:
        raise SystemExit(code)
    notice = out / "IMPORTED.md"
    notice.write_text(notice.read_text() + ATTRIBUTION)
    for k in KITS:
        imported = out / f"hebi_{k}.yaml"
        write_atomic(ROOT / "assemblies" / imported.name, shipped_assembly(imported, k))
        imported.unlink()
        print(f"wrote assemblies/{imported.name}")


if __name__ == "__main__":
    ship()
