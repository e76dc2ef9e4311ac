#!/usr/bin/env bash
# Install (see install.sh), check that a wheel is a complete modarm (wheel_check.sh:
# build, install into a fresh venv, run it outside the tree), then run the test suite:
# the default suite (python -m pytest -q -n 2 --dist loadfile: two worker processes, each
# test file on one of them so that its module fixtures run once; MODARM_TEST_WORKERS sets
# the number), then the slow suite (python -m pytest -q -m slow, one process: the 600 s
# long-run guard, the 20 s runs on every assembly, the reference-backend claim, the Dask
# cluster with a worker killed; docs/guide/development.md "Tests" says what and how long).
# Before them: the documentation site is built with warnings as errors (docs.sh).
#
#   bash scripts/test.sh            both suites (this is what CI runs: .ci/run)
#   bash scripts/test.sh --fast     the default suite only (a few minutes)
#   bash scripts/test.sh --slow     the slow suite only
#
# Extra arguments go to pytest (both runs), e.g. `bash scripts/test.sh --fast -x tests/test_sim.py`.
set -euo pipefail
cd "$(dirname "$0")/.."
suites="default slow"
case "${1:-}" in
  --fast) suites="default"; shift ;;
  --slow) suites="slow"; shift ;;
esac
bash scripts/install.sh
. .venv/bin/activate
bash scripts/wheel_check.sh
bash scripts/docs.sh "$(mktemp -d)/html"   # the documentation site, warnings as errors
for suite in $suites; do
  start=$(date +%s)
  rc=0
  if [ "$suite" = default ]; then
    python -m pytest -q -n "${MODARM_TEST_WORKERS:-2}" --dist loadfile "$@" || rc=$?
  else
    python -m pytest -q -m slow "$@" || rc=$?
  fi
  if [ "$rc" = 5 ]; then  # pytest: no test selected (extra arguments naming no test of this suite)
    echo "scripts/test.sh: no $suite test selected by: $*"
  elif [ "$rc" != 0 ]; then
    exit "$rc"
  else
    echo "scripts/test.sh: $suite suite passed in $(( $(date +%s) - start )) s"
  fi
done
