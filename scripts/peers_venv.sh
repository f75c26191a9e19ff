#!/usr/bin/env bash
# Today's peers in a virtual environment of their own: OpenImageIO 3.x (the `openimageio`
# wheel: oiiotool and the Python module) and OpenEXR 3.5 (the `openexr` wheel), with NumPy,
# installed from PyPI by pip once and kept (a second call only checks them). Prints the
# environment's folder.
#
#   VENV="$(bash scripts/peers_venv.sh [DIR])"     (default: $DEEPCUT_PEERS_VENV or build/peers-venv)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV="${1:-${DEEPCUT_PEERS_VENV:-build/peers-venv}}"
PINS=("openimageio==3.2.*" "openexr==3.5.*" "numpy")
PYTHON="${DEEPCUT_PEERS_PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
  "$PYTHON" -m venv "$VENV" >&2
fi
if ! "$VENV/bin/python" -c 'import OpenImageIO, OpenEXR, numpy' >/dev/null 2>&1; then
  echo "installing ${PINS[*]} into $VENV" >&2
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2 || true
  "$VENV/bin/python" -m pip install -q "${PINS[@]}" >&2
fi
"$VENV/bin/python" - >&2 <<'PY'
import OpenImageIO, OpenEXR
print(f"peers: OpenImageIO {OpenImageIO.VERSION_STRING}, OpenEXR {OpenEXR.__version__}")
PY
cd "$VENV" && pwd
