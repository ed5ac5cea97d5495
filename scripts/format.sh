#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Applies .clang-format to every C++ file git tracks (git add a new file first), or, with
# --check, lists the files that do not follow it and exits 1. It needs clang-format 14
# (Debian 12's; scripts/setup.sh installs it): another version may lay out a line
# differently, so --check refuses to judge with one.
#   scripts/format.sh            rewrite the files in place
#   scripts/format.sh --check    exit 0 when every file follows .clang-format
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
mode=apply
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  -h|--help) awk 'NR >= 3 && !/^#/ {exit} NR >= 3 {sub(/^# ?/, ""); print}' "$0"; exit 0 ;;
  *) echo "format: unknown option '$1' (usage: scripts/format.sh [--check])" >&2; exit 2 ;;
esac
tool="$(command -v clang-format-14 || command -v clang-format || true)"
if [ -z "$tool" ]; then
  echo "format: no clang-format (apt-get install clang-format-14, or scripts/setup.sh)" >&2
  exit 2
fi
version="$("$tool" --version)"
if ! grep -q "version 14\." <<<"$version"; then
  echo "format: $tool is '$version', not clang-format 14, whose layout .clang-format fixes" >&2
  exit 2
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
else  # a tarball of the tree: its source folders
  mapfile -t files < <(find framework plugins examples tests fuzz bench python \
                         \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.cc' \) | sort)
fi
if [ "$mode" = apply ]; then
  "$tool" -i --style=file "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  "$tool" --style=file --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'format: %s does not follow .clang-format\n' "${bad[@]}" >&2
  echo "format: ${#bad[@]} of ${#files[@]} files; scripts/format.sh rewrites them" >&2
  exit 1
fi
echo "format: all ${#files[@]} C++ files follow .clang-format"
