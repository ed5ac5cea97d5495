#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Quick-start command 1: set up, build, and run the main experiment (Table 1).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/setup.sh"
# Only what the main job needs (the tools and plug-ins, target curio_main); the test
# command builds the rest.
"$root/scripts/build.sh" --target curio_main
cd "$root"
# --resume --force: an interrupted run goes on where it stopped; results of another
# configuration or build are replaced.
exec "${CURIO_BUILD_DIR:-$root/build}/bin/curio-run" experiments/table1.yaml --resume --force "$@"
