#!/usr/bin/env bash
# Install (see install.sh) and run the main job: the paper's section IV on both
# configurations (figures, tables and offline HTML replays under results/paper/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install.sh
. .venv/bin/activate
modarm reproduce --out results/paper "$@"
