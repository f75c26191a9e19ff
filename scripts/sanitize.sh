#!/usr/bin/env bash
# Memory and undefined-behaviour checks of the C ABI, one command, zero reports:
#
#   1. asan:     the Rust library built with -Zsanitizer=address (and debug assertions and
#                overflow checks), every C++ target with -fsanitize=address,undefined (the
#                tests, the adapter tests, the examples, the programs the tests run); every
#                ctest runs but those that test the install or build another copy of the
#                library (install*, consumer*, plain_*: no instrumented code of ours) and
#                adapters.no_leaks (valgrind cannot run an ASan program: step 2 runs it);
#                any report fails it.
#   2. valgrind: memcheck over every C++ test program of a plain build: the C ABI tests
#                (deepcut_capi_tests), all of deepcut_cpp_tests (the file calls
#                deepcut_file_* included) and the adapter tests, definite leaks as errors
#                (rayon's pool holds memory until exit: "possibly lost" and "still reachable"
#                are not errors). VALGRIND_FILTER (a gtest filter, default every test)
#                narrows deepcut_cpp_tests.
#
# ThreadSanitizer is not run: rustc only links -Zsanitizer=thread code against a standard
# library rebuilt with TSan (-Zbuild-std, from the rust-src component, not installed here and
# not downloadable offline). Forced past that (-Cunsafe-allow-abi-mismatch=sanitizer, linked
# with rustc's TSan runtime, as GCC's lacks the __tsan_memcpy LLVM emits), the prebuilt std
# hides the synchronisation of rayon's job hand-offs and every result a worker hands back is
# reported as a race: 5427 reports over the concurrency test (in deepcut, rayon and the test,
# on data written by rayon's workers), which cannot be told from real races without an
# instrumented std. Install rust-src and build std with TSan to run it.
#
#   bash scripts/sanitize.sh [build-dir] [steps]   (default build-sanitize/, "asan valgrind")
#
# Only the stable toolchain is needed: -Zsanitizer is a nightly flag that stable rustc accepts
# with RUSTC_BOOTSTRAP=1 (as in scripts/fuzz.sh). The library is built with an explicit
# --target (CMake's DEEPCUT_RUST_TARGET) so the flag reaches it and not build scripts or proc
# macros. Environment: DEEPCUT_JOBS (default 2), DEEPCUT_DATA (as for scripts/test.sh),
# SANITIZE_FILTER (ctest -R regex for the asan step, default every C++ test).
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT="$(pwd)"
BUILD="${1:-build-sanitize}"
STEPS="${2:-asan valgrind}"
mkdir -p "$BUILD"
BUILD="$(cd "$BUILD" && pwd)"
JOBS="${DEEPCUT_JOBS:-2}"
export CARGO_BUILD_JOBS="$JOBS"
HOST="$(rustc -vV | sed -n 's/^host: //p')"
START=$SECONDS
step() { printf '\n===== %s [%ss] =====\n' "$*" "$((SECONDS - START))"; }
has() { [[ " $STEPS " == *" $1 "* ]]; }

# Configures $1 with C/C++ flags $2 and RUSTFLAGS $3 (empty: a plain build for the host) and
# builds every target (what ctest runs is built, not only the test programs).
build() {
  local dir="$1" cflags="$2" rustflags="$3"
  local target=() env=(env -u RUSTFLAGS -u RUSTC_BOOTSTRAP)
  if [ -n "$rustflags" ]; then
    target=("-DDEEPCUT_RUST_TARGET=$HOST")
    env=(env "RUSTFLAGS=$rustflags" RUSTC_BOOTSTRAP=1)
  fi
  "${env[@]}" cmake -S "$ROOT" -B "$dir" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_C_FLAGS=$cflags" "-DCMAKE_CXX_FLAGS=$cflags" \
    "-DCMAKE_EXE_LINKER_FLAGS=$cflags" \
    "-DDEEPCUT_CARGO_TARGET_DIR=$dir/cargo" "${target[@]}" >"$dir.configure.log"
  "${env[@]}" cmake --build "$dir" -j "$JOBS"
}

if has asan; then
  step "asan: AddressSanitizer + UndefinedBehaviorSanitizer build"
  build "$BUILD/asan" "-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    "-Zsanitizer=address -Cdebug-assertions=on -Coverflow-checks=on -Cforce-frame-pointers=yes"
  step "asan: ctest"
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  (cd "$BUILD/asan" && ctest --output-on-failure -j "$JOBS" \
    -E '^(install|installed_|consumer|plain_|adapters\.no_leaks$)' \
    ${SANITIZE_FILTER:+-R "$SANITIZE_FILTER"})
  unset ASAN_OPTIONS UBSAN_OPTIONS
fi

if has valgrind; then
  command -v valgrind >/dev/null || { echo "valgrind not found (apt-get install valgrind)" >&2; exit 1; }
  step "valgrind: plain build"
  build "$BUILD/plain" "" ""
  memcheck() {
    local t0=$SECONDS
    valgrind --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
      --show-leak-kinds=definite --fair-sched=yes --quiet "$@"
    echo "valgrind: $(basename "$1") clean in $((SECONDS - t0)) s"
  }
  # The tests find the data and the programs they run as under ctest.
  cd "$BUILD/plain/cpp_tests"
  step "valgrind: memcheck over the C ABI tests"
  memcheck ./deepcut_capi_tests
  step "valgrind: memcheck over deepcut_cpp_tests (${VALGRIND_FILTER:-every test})"
  memcheck ./deepcut_cpp_tests "--gtest_filter=${VALGRIND_FILTER:-*}"
  step "valgrind: memcheck over the adapter tests"
  memcheck ./deepcut_adapter_tests
  cd "$ROOT"
fi

step "Clean in $((SECONDS - START)) s"
