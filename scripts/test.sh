#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Quick-start command 2: set up, build, and run the whole test suite.
#   --sanitize  the same with ASan + UBSan (g++, -O1 -g) in build-asan/ (or
#               $CURIO_ASAN_BUILD_DIR); any sanitizer report fails its test.
# Further arguments go to ctest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
if [ "${1:-}" = "--sanitize" ]; then
  shift
  "$root/scripts/setup.sh" --sanitize
  export CURIO_BUILD_DIR="${CURIO_ASAN_BUILD_DIR:-$root/build-asan}"
  # A folder of its own: the flags apply to everything, plug-ins included (they are
  # dlopen'ed into sanitized tools). Benchmarks are not tests, so they are not built.
  export CURIO_CMAKE_ARGS="-DCMAKE_BUILD_TYPE=Debug -DCURIO_SANITIZE=ON \
-DCURIO_BUILD_BENCHMARKS=OFF ${CURIO_CMAKE_ARGS:-}"
  [ -f "$CURIO_BUILD_DIR/CMakeCache.txt" ] || export CC=gcc CXX=g++
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Full stacks for every allocation (about 30% slower) only where Open MPI runs: a leak
  # inside a library built without frame pointers is otherwise one frame deep, too short to
  # match scripts/lsan.supp, whose entries each name a library that is not curio's. MPI is
  # initialised only under mpirun, so the other tests keep the fast unwinder.
  export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
  full_stacks="$LSAN_OPTIONS:fast_unwind_on_malloc=0"
  started=$SECONDS
  status=0
  if ! "$root/scripts/build.sh"; then
    # Test discovery runs each test program at build time, so a program that crashes under
    # the sanitizers fails the build. Build everything else and run it: ctest then lists
    # that program as not built, beside every other failure.
    status=1
    case "$(sed -n 's/^CMAKE_GENERATOR:INTERNAL=//p' "$CURIO_BUILD_DIR/CMakeCache.txt")" in
      Ninja*) keep_going=(-k 0) ;;
      *) keep_going=(-k) ;;
    esac
    cmake --build "$CURIO_BUILD_DIR" -j "${CURIO_JOBS:-$(nproc)}" -- "${keep_going[@]}" || true
  fi
  built=$SECONDS
  jobs=(-j "${CURIO_JOBS:-$(nproc)}")
  if [ $# -eq 0 ]; then
    (cd "$CURIO_BUILD_DIR" && ctest --output-on-failure "${jobs[@]}" -E Mpi) || status=1
    (cd "$CURIO_BUILD_DIR" && LSAN_OPTIONS="$full_stacks" ctest --output-on-failure "${jobs[@]}" -R Mpi) ||
      status=1
  else
    (cd "$CURIO_BUILD_DIR" && LSAN_OPTIONS="$full_stacks" ctest --output-on-failure "${jobs[@]}" "$@") ||
      status=1
  fi
  echo "test: sanitized build $((built - started)) s, tests $((SECONDS - built)) s" \
       "($CURIO_BUILD_DIR)"
  exit $status
fi
# PyTorch for the Python policy example's training test (tests/python).
"$root/scripts/setup.sh" --torch
# In CI a warning in curio's own code fails the build (and so the run).
if [ "${CI:-}" = "true" ]; then export CURIO_CMAKE_ARGS="-DCURIO_WERROR=ON ${CURIO_CMAKE_ARGS:-}"; fi
"$root/scripts/build.sh"
cd "${CURIO_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "${CURIO_JOBS:-$(nproc)}" "$@"
