#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The browser tests (tests/browser/: curio-ask's page and report.html): installs Chromium and
# Node.js (scripts/setup.sh --browser) and puppeteer-core (npm ci in tests/browser; never a
# browser download: the test drives Debian's /usr/bin/chromium), then configures and builds
# (so that CMake registers the test) and runs it with CTest.
#   --update-docs  also copy curio-ask's screenshots to docs/img/ (mid-dialog, at 800 and
#                  1920 px, the object panel at 1280 px); the README's report.html shots come from scripts/readme-shots.sh
# Further arguments go to ctest.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
update_docs=0
if [ "${1:-}" = "--update-docs" ]; then
  update_docs=1
  shift
fi
"$root/scripts/setup.sh" --browser
(
  cd "$root/tests/browser"
  # puppeteer-core has no install step that fetches a browser; skip any script all the same.
  if [ -f package-lock.json ]; then
    npm ci --no-audit --no-fund --ignore-scripts
  else
    npm install --no-audit --no-fund --ignore-scripts
  fi
)
"$root/scripts/build.sh"
build="${CURIO_BUILD_DIR:-$root/build}"
# --no-tests=error: a test CMake did not register must fail here, not pass unnoticed.
(cd "$build" && ctest --no-tests=error -R "Curio(Ask|Report)Browser" --output-on-failure "$@")
if [ "$update_docs" = 1 ]; then
  mkdir -p "$root/docs/img"
  for shot in curio-ask curio-ask-800 curio-ask-1920 curio-ask-label-1280; do
    cp "$build/tests/browser/screenshots/$shot.png" "$root/docs/img/$shot.png"
  done
  echo "browser-tests: docs/img/curio-ask*.png updated"
fi
