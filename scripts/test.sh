#!/usr/bin/env bash
# Sets up every environment (core runtime, headless Blender 4.2 and 5.0) and runs all tests:
# the core's tests in the core runtime, the add-on's tests in each Blender version.
# Extra arguments go to every pytest run (e.g. -k navmesh, -x).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --blender-all

status=0
run_suite() {  # run_suite LABEL PYTHON TEST_DIR [pytest args...]
  local label=$1 python=$2 dir=$3; shift 3
  echo "=== $label ==="
  set +e
  "$python" -m pytest "$dir" "$@"
  local rc=$?
  set -e
  if [ $rc -ne 0 ]; then
    echo "=== $label: pytest exited with $rc ==="
    status=1
  fi
}
run_suite "core (Python $(.venv/bin/python -c 'import sys;print(sys.version.split()[0])'))" .venv/bin/python tests/core "$@"
run_suite "add-on on Blender 5.0" .venv-bpy50/bin/python tests/blender "$@"
run_suite "add-on on Blender 4.2 LTS" .venv-bpy42/bin/python tests/blender "$@"
exit $status
