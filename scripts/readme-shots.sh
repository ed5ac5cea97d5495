#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Remakes the README's report.html shots (docs/img/report.png, report-dialogs.png) from the
# run the README names: Table 1's protocol at 2 folds of 20 images per split, then the page
# captured at 1280 px in Debian's Chromium (tests/browser/readme_shots.mjs). About 3 minutes
# on 2 cores with the data cached.
#   scripts/readme-shots.sh [--out DIR]   (default: docs/img; the run goes to a scratch folder)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/docs/img"
case "${1:-}" in
  --out) out="${2:?--out needs a folder}" ;;
  -h|--help) sed -n '3,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) echo "readme-shots: unknown argument '$1' (see --help)" >&2; exit 2 ;;
esac
"$root/scripts/setup.sh" --browser
(cd "$root/tests/browser" && npm ci --no-audit --no-fund --ignore-scripts >/dev/null)
"$root/scripts/build.sh" >/dev/null
build="${CURIO_BUILD_DIR:-$root/build}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/curio-readme-shots.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT
# The README's command, word for word, with the results put in the scratch folder.
"$build/bin/curio-run" "$root/experiments/table1.yaml" --set protocol.folds=2 \
  --set protocol.images_per_fold=20 --set datasets.standard.generate.count=40 \
  --set datasets.novel.generate.count=40 --set datasets.mixed.generate.count=40 \
  --set output_dir="$scratch" --quiet
mkdir -p "$out"
node "$root/tests/browser/readme_shots.mjs" "$scratch/table1/report.html" "$out"
