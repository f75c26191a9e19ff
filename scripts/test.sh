#!/usr/bin/env bash
# The project's one test command: system packages, Rust formatting, lints, docs and tests, then the
# CMake build (Release) and every ctest (C++ tests against OpenEXR and OpenImageIO, the
# installed package, the installed headers), then the Python package installed into a venv
# and its pytest tests, and the conformance runner on deepcut and its peers.
#
#   bash scripts/test.sh [build-dir]     (default: build/, or $DEEPCUT_BUILD_DIR)
#
# Environment: DEEPCUT_JOBS (default 2), DEEPCUT_DATA (test data folder, default
# ../shared/data), CARGO_TARGET_DIR (default <build-dir>/cargo, shared by every cargo step).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD_DIR="${1:-${DEEPCUT_BUILD_DIR:-build}}"
mkdir -p "$BUILD_DIR"
BUILD_DIR="$(cd "$BUILD_DIR" && pwd)"
JOBS="${DEEPCUT_JOBS:-2}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$BUILD_DIR/cargo}"
export CARGO_BUILD_JOBS="$JOBS"

START=$SECONDS
step() { printf '\n===== %s [%ss] =====\n' "$*" "$((SECONDS - START))"; }

step "System packages"
PACKAGES=(libopenexr-dev libopenimageio-dev openimageio-tools libgtest-dev nlohmann-json3-dev cmake pkg-config g++
  python3-venv python3-pip python3-numpy python3-pytest python3-openimageio)
if command -v dpkg >/dev/null 2>&1; then
  MISSING=()
  for p in "${PACKAGES[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || MISSING+=("$p")
  done
  if ((${#MISSING[@]})); then
    echo "installing: ${MISSING[*]}"
    SUDO=()
    if [ "$(id -u)" -ne 0 ]; then SUDO=(sudo); fi
    "${SUDO[@]}" apt-get update
    "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y "${MISSING[@]}"
  else
    echo "all present: ${PACKAGES[*]}"
  fi
else
  echo "no dpkg: assuming ${PACKAGES[*]} (or equivalents) are installed"
fi
command -v cargo >/dev/null 2>&1 || { echo "cargo not found: install Rust (rustup) first" >&2; exit 1; }
cargo --version

step "Python oracle (mpmath, pinned)"
# The conformance test regenerates tests/vectors from scripts/oracle.py and compares.
PINNED="$(sed -n 's/^mpmath==//p' scripts/requirements-oracle.txt)"
if ! python3 -c "import mpmath, sys; sys.exit(mpmath.__version__ != '$PINNED')" >/dev/null 2>&1; then
  python3 -m pip install -q -r scripts/requirements-oracle.txt ||
    python3 -m pip install -q --break-system-packages -r scripts/requirements-oracle.txt
fi
python3 -c "import mpmath; print('mpmath', mpmath.__version__)"

step "cargo fmt --check"
cargo fmt --all -- --check

step "No module imports one that imports it"
python3 scripts/module_cycles.py src cli/src

step "The fuzz targets build"
# fuzz/ is a workspace of its own, built by scripts/fuzz.sh with --locked and sanitizer flags
# outside this command: checked here so that a change to the library's API or dependencies
# cannot leave the fuzz runs unbuildable (about 30 s).
cargo check --locked --manifest-path fuzz/Cargo.toml --bins

step "cargo clippy -D warnings"
cargo clippy --all-targets --locked -- -D warnings

step "cargo doc -D warnings"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps -p deepcut --locked

step "cargo test"
cargo test --locked

step "CMake configure (Release) in $BUILD_DIR"
# The command is built in the library's cargo run: alone, it would compile the library again.
cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DDEEPCUT_BUILD_COMMAND=ON \
  "-DDEEPCUT_CARGO_TARGET_DIR=$CARGO_TARGET_DIR"

step "CMake build (-j$JOBS)"
cmake --build "$BUILD_DIR" -j "$JOBS"

step "ctest"
JUNIT="$BUILD_DIR/ctest-results.xml"
(cd "$BUILD_DIR" && ctest --output-on-failure -j "$JOBS" --output-junit "$JUNIT")

step "Python package: pip install ./python into a venv, pytest"
# Debian's python3 (where apt put numpy, pytest and OpenImageIO), not another one on PATH.
PYTHON="${DEEPCUT_PYTHON:-$(command -v /usr/bin/python3 || command -v python3)}"
VENV="$BUILD_DIR/venv"
"$PYTHON" -m venv --system-site-packages "$VENV"
# Offline: the build uses the system's setuptools, and installs the library CMake's cargo run
# just built (cargo run again for the library alone would compile it again, without the
# command's features, over the same file).
DEEPCUT_LIBRARY="$CARGO_TARGET_DIR/release/libdeepcut.so" \
  "$VENV/bin/python" -m pip install -q --no-build-isolation --force-reinstall --no-deps "$ROOT/python"
cargo build --release --locked -p deepcut-cli   # built by CMake's run: cargo finds it fresh
export DEEPCUT_CLI="$CARGO_TARGET_DIR/release/deepcut"
export DEEPCUT_OPENEXR_ADAPTOR="$BUILD_DIR/cpp_tests/deepcut_openexr_adaptor"
# The venvs of the tools some tests run from PyPI (the farm engines', today's OpenImageIO and
# OpenEXR wheels), made once and kept here; without pip or network those tests are skipped.
export DEEPCUT_TOOL_VENVS="$BUILD_DIR"
export DEEPCUT_EXR_CHECK="$BUILD_DIR/cpp_tests/deepcut_exr_check"
# From outside the checkout, so that the installed package is the one imported.
(cd "$BUILD_DIR" && "$VENV/bin/python" -c 'import deepcut; print("deepcut", deepcut.__version__, "from", deepcut.library_path)')
(cd "$BUILD_DIR" && "$VENV/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/python/tests")

step "Conformance runner: deepcut, then OpenEXR and OpenImageIO beside it"
(cd "$BUILD_DIR" && "$VENV/bin/python" -m deepcut.conformance) >"$BUILD_DIR/conformance-deepcut.md"
grep -v '^|' "$BUILD_DIR/conformance-deepcut.md"
# Exit 1 = some cases outside their bound: the peers' known failures, reported, not fatal.
rc=0
(cd "$BUILD_DIR" && "$VENV/bin/python" -m deepcut.conformance --impl openexr --impl openimageio) \
  >"$BUILD_DIR/conformance-peers.md" || rc=$?
grep -v '^|' "$BUILD_DIR/conformance-peers.md"
if [ "$rc" -gt 1 ]; then echo "the conformance runner could not run the peers (exit $rc)" >&2; exit 1; fi
echo "tables: $BUILD_DIR/conformance-deepcut.md, $BUILD_DIR/conformance-peers.md"

step "Measured figures"
# Every test's output is kept in the JUnit file; the figures are its [figures] lines.
grep -o '\[figures\][^<]*' "$JUNIT" |
  sed -e 's/&lt;/</g' -e 's/&gt;/>/g' -e 's/&quot;/"/g' -e "s/&apos;/'/g" -e 's/&amp;/\&/g' || true

step "All green in $((SECONDS - START)) s"
