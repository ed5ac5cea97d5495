#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Quick-start command 2: set up, build, and run the whole test suite.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
cd "${CURIO_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "${CURIO_JOBS:-$(nproc)}" "$@"
