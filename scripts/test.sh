#!/usr/bin/env bash
# The test command (README): installs what the tests need, then lint, format check, types, tests.
#   ./scripts/test.sh [pytest args...]
# Debian packages (Xvfb, xdotool, Mesa's EGL/GL) are installed when missing, if we are root.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
DEBIAN_PACKAGES=(xvfb xauth xdotool x11-utils libgl1 libglx-mesa0 libgl1-mesa-dri libegl1 libegl-mesa0 libgbm1)

missing=()
for pkg in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "== installing Debian packages: ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "missing Debian packages: ${missing[*]} (run as root, or install them: apt-get install ${missing[*]})" >&2
    exit 1
  fi
fi

echo "== installing surfwalk with its test extras"
"$PYTHON" -m pip install -q --disable-pip-version-check -e '.[test]'

echo "== installing the Khronos glTF validator (npm, into tools/gltf-validator/node_modules)"
if [ ! -d tools/gltf-validator/node_modules/gltf-validator ]; then
  if ! command -v npm >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
      apt-get update -qq
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
    else
      echo "npm is needed for the glTF validator (Debian: apt-get install nodejs npm)" >&2
      exit 1
    fi
  fi
  npm ci --prefix tools/gltf-validator --no-audit --no-fund --loglevel=error
fi

echo "== ruff check";  "$PYTHON" -m ruff check src tests benchmarks examples tools
echo "== ruff format"; "$PYTHON" -m ruff format --check src tests benchmarks examples tools
echo "== mypy";        "$PYTHON" -m mypy
echo "== pytest";      "$PYTHON" -m pytest "$@"
