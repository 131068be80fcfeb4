#!/usr/bin/env bash
# The surface tests with the lowest trimesh that pyproject.toml allows, in a throwaway venv
# (issue 9 item 1: the version floor must be one that works).
#   ./scripts/test_trimesh_floor.sh [pytest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
floor=$(sed -n 's/.*"trimesh>=\([0-9.]*\)".*/\1/p' pyproject.toml)
venv=$(mktemp -d)/venv
trap 'rm -rf "$(dirname "$venv")"' EXIT
"$PYTHON" -m venv --system-site-packages "$venv"
"$venv/bin/python" -m pip install -q --disable-pip-version-check "trimesh==$floor"
echo "== trimesh $("$venv/bin/python" -c 'import trimesh; print(trimesh.__version__)')"
PYTHONPATH=src "$venv/bin/python" -m pytest -p no:cacheprovider -q tests/surface tests/test_cli_terrain_options.py "$@"
