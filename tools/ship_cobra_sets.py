"""Regenerate the shipped CoBRA module sets and their assemblies.

Imports the two module sets that ship in the timor-python 1.1.1 wheel (copies in
``../shared/external/timor/``, MIT licence) with ``modarm import cobra`` into
``modules/improv/`` and ``modules/geometric/``, and writes one assembly per Timor
assembly record in ``tests/fixtures/timor/records/`` to ``assemblies/<record>.yaml``
(built from the default library, so without a ``library:`` key).

Run: ``python tools/ship_cobra_sets.py [--timor-data DIR]``.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

from modarm.assembly.spec import dump_assembly
from modarm.cli import main
from modarm.importers.cobra import read_cobra_set
from modarm.importers.cobra_assembly import read_cobra_assembly
from modarm.util.atomic import write_atomic

ROOT = Path(__file__).resolve().parents[1]
RECORDS = ROOT / "tests" / "fixtures" / "timor" / "records"
#: shipped folder name -> (folder in the timor data, record-name prefix, import options)
SETS = {
    "improv": ("IMPROV", "improv_", ["--repair-inertia"]),
    "geometric": ("geometric_primitive_modules", "geo_", []),
}
ATTRIBUTION = """
Source: the sample module set '{folder}' shipped in the timor-python 1.1.1 wheel
(Timor, TU Munich, https://pypi.org/project/timor-python/), MIT licence: see LICENSE
(Copyright (c) 2022 tum-cps). Regenerate with `python tools/ship_cobra_sets.py`.
"""


def ship(timor_data: Path) -> None:
    for name, (folder, prefix, options) in SETS.items():
        src = timor_data / folder / "modules.json"
        out = ROOT / "modules" / name
        code = main(["import", "cobra", str(src), "-o", str(out), "--force", *options])
        if code:
            raise SystemExit(code)
        notice = out / "IMPORTED.md"
        notice.write_text(notice.read_text() + ATTRIBUTION.format(folder=folder))
        cset = read_cobra_set(src, repair_inertia="--repair-inertia" in options)
        for record in sorted(RECORDS.glob(f"{prefix}*.json")):
            spec = read_cobra_assembly(record, cset)
            spec = replace(
                spec,
                source=None,
                description=spec.description.replace(
                    "imported from the Timor assembly record",
                    f"CoBRA {folder} modules, Timor assembly record",
                ),
            )
            write_atomic(ROOT / "assemblies" / f"{record.stem}.yaml", dump_assembly(spec))
            print(f"wrote assemblies/{record.stem}.yaml")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--timor-data",
        type=Path,
        default=ROOT.parent / "shared" / "external" / "timor",
        help="folder holding IMPROV/ and geometric_primitive_modules/",
    )
    ship(parser.parse_args().timor_data)
