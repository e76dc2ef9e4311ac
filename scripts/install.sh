#!/usr/bin/env bash
# Install modarm and everything its tests need into ./.venv (idempotent).
# Debian's chromium (for the browser tests of the viewer) is installed with apt-get when
# running as root and it is missing; Playwright drives it, it never downloads a browser.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi
PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
python -m pip install -q -e ".[test,docs]"
# compile the simulation core once (numba, ~30 s), so a first run does not wait for it
python -m modarm.sim.warmup
