#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds curio's libFuzzer targets (fuzz/) with clang 14 in build-fuzz/ and runs each for a
# while on a working copy of its seed corpus. Exits non-zero when any run left a crash,
# timeout, leak or out-of-memory input behind, and prints where.
set -euo pipefail

usage() {
  cat <<'EOF'
usage: scripts/fuzz.sh [--seconds S] [--target NAME] [--keep-going]

  --seconds S    fuzz each target for S seconds (default 30)
  --target NAME  only this target (repeatable); default: every fuzz/fuzz_*.cpp
  --keep-going   libFuzzer's fork mode: record a finding and go on fuzzing, instead of
                 stopping at the first one (finds more than one bug per run)
  -h, --help     this text

Build folder: $CURIO_FUZZ_BUILD_DIR (default build-fuzz/). Per target: the working corpus
build-fuzz/corpus-work/<target> (seeded from fuzz/corpus/<target>, kept between runs), the
log build-fuzz/fuzz-logs/<target>.log, and findings under build-fuzz/artifacts/<run>/<target>/.
Reproduce a finding: build-fuzz/fuzz/<target> <file>
EOF
}

root="$(cd "$(dirname "$0")/.." && pwd)"
build="${CURIO_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds=30
keep_going=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="${2:?--seconds needs a value}"; shift 2 ;;
    --seconds=*) seconds="${1#*=}"; shift ;;
    --target) targets+=("${2:?--target needs a name}"); shift 2 ;;
    --target=*) targets+=("${1#*=}"); shift ;;
    --keep-going) keep_going=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "fuzz: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$seconds" in ''|*[!0-9]*) echo "fuzz: --seconds needs a whole number" >&2; exit 2 ;; esac
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$root"/fuzz/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
for t in "${targets[@]}"; do
  if [ ! -f "$root/fuzz/$t.cpp" ]; then
    echo "fuzz: no target '$t' (fuzz/$t.cpp)" >&2
    exit 2
  fi
done

"$root/scripts/setup.sh" --fuzz

generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" ${generator[@]+"${generator[@]}"} \
  -DCURIO_BUILD_FUZZERS=ON -DCURIO_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build" -j "${CURIO_JOBS:-$(nproc)}" --target "${targets[@]}"

run="$(date +%Y%m%d-%H%M%S)"
logs="$build/fuzz-logs"
mkdir -p "$logs"
findings=()
for t in "${targets[@]}"; do
  work="$build/corpus-work/$t"
  artifacts="$build/artifacts/$run/$t"
  mkdir -p "$work" "$artifacts"
  [ -d "$root/fuzz/corpus/$t" ] && cp -n "$root/fuzz/corpus/$t"/* "$work"/ 2>/dev/null || true
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$artifacts/")
  [ -f "$root/fuzz/dict/$t.dict" ] && args+=(-dict="$root/fuzz/dict/$t.dict")
  [ "$keep_going" = 1 ] && args+=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  started=$SECONDS
  # libFuzzer's own status says nothing the artifacts do not; the log keeps the details.
  (cd "$artifacts" && "$build/fuzz/$t" "${args[@]}" "$work") >"$logs/$t.log" 2>&1 || true
  elapsed=$((SECONDS - started))
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$logs/$t.log" | tail -n 1)"
  if [ -z "$execs" ]; then  # fork mode prints no final stats: take the last status line
    execs="$(sed -n 's/^#\([0-9][0-9]*\).*/\1/p' "$logs/$t.log" | tail -n 1)"
  fi
  found=()
  while IFS= read -r f; do found+=("$f"); done < <(
    find "$artifacts" -maxdepth 1 -type f \
      \( -name 'crash-*' -o -name 'timeout-*' -o -name 'leak-*' -o -name 'oom-*' \) | sort)
  echo "fuzz: $t: ${execs:-0} runs, ${#found[@]} crashes, $elapsed s"
  for f in ${found[@]+"${found[@]}"}; do
    echo "fuzz:   $f (log: $logs/$t.log)"
    findings+=("$f")
  done
done
if [ ${#findings[@]} -gt 0 ]; then
  echo "fuzz: ${#findings[@]} finding(s); reproduce with build-fuzz/fuzz/<target> <file>" >&2
  exit 1
fi
