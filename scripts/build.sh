#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Configures and builds curio in ./build (Release). Extra arguments go to cmake --build.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${CURIO_BUILD_DIR:-$root/build}"
jobs="${CURIO_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCURIO_BUILD_TESTS=ON >/dev/null
cmake --build "$build" -j "$jobs" "$@"
