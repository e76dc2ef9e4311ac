#!/usr/bin/env bash
# A wheel is a complete modarm: build it, install it into a fresh venv outside the
# source tree, and run `modarm assemble`, `verify` and a short `simulate` on a shipped
# assembly named without a path (its modules/assemblies come from the wheel's package data).
#
# Cheap by default: the wheel is installed without its dependencies, which the fresh
# venv borrows from the current environment's site-packages (added after the venv's
# own, so the installed wheel's modarm is the one imported: checked below). WHEEL_CHECK_DEPS=pypi installs the
# dependencies from the index instead (pip's cache makes repeats cheap). The wheel
# itself is built in pip's isolated build environment (setuptools from the index).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
PY=${PYTHON:-python}
WORK=$(mktemp -d "${TMPDIR:-/tmp}/modarm-wheel.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
# nothing of the source tree may leak into the installed modarm
unset PYTHONPATH MODARM_MODULES MODARM_ASSEMBLIES MODARM_INVENTORIES

if ! "$PY" -m pip wheel -q --no-deps -w "$WORK/dist" "$ROOT" > "$WORK/build.log" 2>&1; then
  cat "$WORK/build.log" >&2
  exit 1
fi
WHEEL=$(ls "$WORK"/dist/modarm-*.whl)
"$PY" - "$WHEEL" <<'PYEOF'
import sys, zipfile
names = zipfile.ZipFile(sys.argv[1]).namelist()
for folder in ("modules", "assemblies", "inventories", "benchmarks"):
    n = sum(1 for x in names if x.startswith(f"modarm/data/{folder}/") and not x.endswith("/"))
    if n == 0:
        sys.exit(f"wheel check: {sys.argv[1]} has no modarm/data/{folder}/ files")
    print(f"wheel: modarm/data/{folder}/ {n} files")
PYEOF

"$PY" -m venv "$WORK/venv"
VPY="$WORK/venv/bin/python"
if [ "${WHEEL_CHECK_DEPS:-borrow}" = "pypi" ]; then
  "$VPY" -m pip install -q "$WHEEL"
else
  "$VPY" -m pip install -q --no-deps --no-index "$WHEEL"
  SITE=$("$VPY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  DEPS=$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
  # a site dir (its .pth files run: cmeel's pin needs them), after the venv's own, so the
  # wheel's modarm wins over any modarm there; checked below
  echo "import site; site.addsitedir('$DEPS')" > "$SITE/_modarm_check_deps.pth"
fi

mkdir "$WORK/run" && cd "$WORK/run"
"$VPY" - "$WORK/venv" <<'PYEOF'
import sys
from pathlib import Path
import modarm, modarm.util.paths as p
venv = Path(sys.argv[1]).resolve()
for what in (Path(modarm.__file__), p.MODULES_DIR, p.ASSEMBLIES_DIR, p.INVENTORIES_DIR):
    if venv not in Path(what).resolve().parents:
        sys.exit(f"wheel check: {what} is not inside the fresh venv {venv}")
print(f"wheel: modarm {modarm.__version__} and its data from {venv}")
PYEOF
M="$WORK/venv/bin/modarm"
"$M" modules > /dev/null
"$M" assemble paper_b -o paper_b.urdf > /dev/null
"$M" assemble improv_4dof > /dev/null  # a module set in a sub-folder, with STL meshes
"$M" verify paper_b --samples 8 --json verify.json > /dev/null
"$M" simulate paper_b --duration 0.02 --step 1e-4 --controller pd -o run_h1e-4 > /dev/null
test -s paper_b.urdf && test -s verify.json && test -s run_h1e-4.npz && test -s run_h1e-4.json
echo "wheel check: assemble, verify and simulate ran from the installed wheel"
