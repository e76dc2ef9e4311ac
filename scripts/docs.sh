#!/usr/bin/env bash
# Build the documentation site (Sphinx, docs/conf.py) with warnings as errors, offline.
#
#   bash scripts/docs.sh            into build/docs/html (open build/docs/html/index.html)
#   bash scripts/docs.sh OUT_DIR    into OUT_DIR
#
# Needs the `docs` extra (scripts/install.sh installs it into .venv). The API pages that
# autosummary generates go to docs/api/generated/ (git-ignored, regenerated each build).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/docs/html}
if [ -z "${VIRTUAL_ENV:-}" ] && [ -x .venv/bin/python ]; then . .venv/bin/activate; fi
start=$(date +%s)
rm -rf docs/api/generated   # autosummary's pages, regenerated from the modules as they are now
python -m sphinx -b html -W --keep-going -q -d "$out/.doctrees" docs "$out"
echo "scripts/docs.sh: built $out/index.html in $(( $(date +%s) - start )) s (warnings as errors)"
