#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Configures and builds curio in ./build (Release). Extra arguments go to cmake --build.
# CURIO_BUILD_DIR: another build folder; CURIO_CMAKE_ARGS: more configure arguments
# (whitespace-separated, after the defaults, so they win: scripts/test.sh --sanitize).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${CURIO_BUILD_DIR:-$root/build}"
jobs="${CURIO_JOBS:-$(nproc)}"
read -r -a extra_args <<<"${CURIO_CMAKE_ARGS:-}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCURIO_BUILD_TESTS=ON \
  ${extra_args[@]+"${extra_args[@]}"} >/dev/null
cmake --build "$build" -j "$jobs" "$@"
