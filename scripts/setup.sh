#!/usr/bin/env bash
# Creates the project's Python environments from the pinned requirement files.
#   .venv          the core runtime (torch CPU, numpy 2, navmesh, SDF, body model): what the
#                  Blender add-on starts as its worker process, and what the tests of core use.
#   .venv-bpy50    Blender 5.0 as a Python module (headless), for the demo bake and add-on tests.
#   .venv-bpy42    Blender 4.2 LTS as a Python module, for the add-on tests (only with --blender-all).
# Each environment is rebuilt only when its requirement files change (a stamp holds their hash).
# Usage: scripts/setup.sh [--core-only | --blender-all]
set -euo pipefail
cd "$(dirname "$0")/.."

want_bpy50=1; want_bpy42=0
case "${1:-}" in
  --core-only) want_bpy50=0 ;;
  --blender-all) want_bpy42=1 ;;
  "") ;;
  *) echo "setup.sh: unknown option '$1' (expected --core-only or --blender-all)" >&2; exit 2 ;;
esac

find_python() {
  for candidate in "${PYTHON:-}" python3.11 python3; do
    [ -n "$candidate" ] || continue
    if command -v "$candidate" >/dev/null 2>&1 &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      echo "$candidate"; return 0
    fi
  done
  echo "setup.sh: Python 3.11 is required (the bpy wheels exist only for 3.11); set PYTHON=/path/to/python3.11" >&2
  return 1
}
PY=$(find_python)

# make_env DIR REQUIREMENT_FILES... [-- EXTRA_PIP_ARGS...]
make_env() {
  local dir=$1; shift
  local files=() extra=()
  while [ $# -gt 0 ]; do
    if [ "$1" = "--" ]; then shift; extra=("$@"); break; fi
    files+=("$1"); shift
  done
  local stamp
  stamp=$(cat "${files[@]}" | sha256sum | cut -d' ' -f1)
  if [ -f "$dir/.stamp" ] && [ "$(cat "$dir/.stamp")" = "$stamp" ]; then
    echo "[setup] $dir is up to date"; return 0
  fi
  echo "[setup] creating $dir from ${files[*]}"
  rm -rf "$dir"
  "$PY" -m venv "$dir"
  "$dir/bin/python" -m pip install --quiet --upgrade pip
  local args=()
  for f in "${files[@]}"; do
    case "$f" in *.txt|*.lock) args+=(-r "$f") ;; esac
  done
  "$dir/bin/python" -m pip install --quiet "${args[@]}"
  if [ ${#extra[@]} -gt 0 ]; then "$dir/bin/python" -m pip install --quiet "${extra[@]}" > "$dir/pip-extra.log" 2>&1 || { cat "$dir/pip-extra.log" >&2; exit 1; }; fi
  echo "$stamp" > "$dir/.stamp"
}

make_env .venv requirements/core.lock requirements/dev.txt pyproject.toml -- --no-deps -e .
if [ $want_bpy50 = 1 ]; then make_env .venv-bpy50 requirements/blender-5.0.txt; fi
if [ $want_bpy42 = 1 ]; then make_env .venv-bpy42 requirements/blender-4.2.txt; fi
