#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Times curio (build/bin/curio-bench) and the PyTorch reference (torch_ref.py, a separate
# measuring instrument that is not part of curio) side by side on this machine: R rounds,
# each running curio then the reference, so that both see the same machine state; then a
# table of medians over the rounds and the ratio reference / curio (> 1: curio is faster).
# One thread each: curio's kernels are single-threaded.
#
#   scripts/bench-vs-reference.sh --reference DIR [--rounds R] [--out DIR] [-- CURIO_BENCH_ARGS]
#
# DIR holds torch_ref.py and setup.sh (its setup.sh installs Debian's torch and unpacks an
# OpenBLAS into a cache folder). The JSON lines of every run stay in --out (default
# build/bench-vs-reference/).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
reference="" rounds=3 out="$root/build/bench-vs-reference"
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --reference) reference="${2:?--reference needs a folder}"; shift 2 ;;
    --rounds) rounds="${2:?--rounds needs a number}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '3,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench-vs-reference: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [ -z "$reference" ] || [ ! -f "$reference/torch_ref.py" ]; then
  echo "bench-vs-reference: --reference must name the folder with torch_ref.py" >&2
  exit 2
fi
case "$rounds" in ''|*[!0-9]*|0) echo "bench-vs-reference: --rounds needs a positive number" >&2; exit 2 ;; esac
bench="${CURIO_BUILD_DIR:-$root/build}/bin/curio-bench"
[ -x "$bench" ] || { echo "bench-vs-reference: $bench is not built (scripts/build.sh)" >&2; exit 2; }
blas="$(bash "$reference/setup.sh" | tail -n 1)"
mkdir -p "$out"
for r in $(seq 1 "$rounds"); do
  echo "bench-vs-reference: round $r/$rounds: curio-bench" >&2
  "$bench" --threads 1 --arch paper ${extra[@]+"${extra[@]}"} > "$out/curio_$r.jsonl"
  echo "bench-vs-reference: round $r/$rounds: the PyTorch reference (OpenBLAS)" >&2
  LD_LIBRARY_PATH="$blas" /usr/bin/python3 "$reference/torch_ref.py" --threads 1 > "$out/torch_$r.jsonl"
done
/usr/bin/python3 - "$out" "$rounds" <<'EOF'
import json, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
def load(prefix):
    runs = []
    for r in range(1, rounds + 1):
        with open(f"{out}/{prefix}_{r}.jsonl") as f:
            runs.append([json.loads(line) for line in f if line.strip()])
    return runs
curio, torch = load("curio"), load("torch")
# (label, bench, selector, field, higher_is_better)
rows = [("A policy forward, ms/round (K=7)", "A", {"K": 7}, "policy_ms_per_round", False),
        ("A with the environment step, ms/round", "A", {"K": 7}, "round_with_env_ms", False),
        ("B A2C update, ms/round (K=7, T=50)", "B", {"K": 7}, "update_ms_per_round", False),
        ("C 50 Adam steps, N=75, ms", "C", {"N": 75}, "ms_per_50_steps", False),
        ("C 50 Adam steps, N=375, ms", "C", {"N": 375}, "ms_per_50_steps", False),
        ("C 50 Adam steps, N=750, ms", "C", {"N": 750}, "ms_per_50_steps", False),
        ("D Entropy bookkeeping, rounds/s (K=7)", "D", {"K": 7}, "rounds_per_s", True)]
def pick(runs, bench, sel, field, extra=None):
    vals, load = [], []
    for run in runs:
        for j in run:
            if j.get("bench") != bench or j.get("threads") not in (1, "numpy"):
                continue
            if any(j.get(k) != v for k, v in sel.items()):
                continue
            if extra and any(j.get(k) != v for k, v in extra.items()):
                continue
            vals.append(j[field]); load.append(j.get("other_load", 0))
    return vals, load
print("| workload | PyTorch (OpenBLAS) | curio | reference / curio | max other load |")
print("| --- | ---: | ---: | ---: | ---: |")
for label, bench, sel, field, higher in rows:
    t, tl = pick(torch, bench, sel, field)
    extra = {"arch": "paper"} if bench in "AB" else ({"float_products": True} if bench == "C" else None)
    c, cl = pick(curio, bench, sel, field, extra)
    if not t or not c:
        continue
    mt, mc = statistics.median(t), statistics.median(c)
    ratio = mc / mt if higher else mt / mc
    fmt = (lambda v: f"{v:,.0f}") if higher else (lambda v: f"{v:.4g}")
    print(f"| {label} | {fmt(mt)} | {fmt(mc)} | {ratio:.1f}x | {max(tl + cl):.2f} |")
env = [j for j in curio[0] if j.get("bench") == "env"][0]
print(f"\ncurio: {env['compiler']} {env['cxx_flags']}, Eigen {env['eigen']} ({env['eigen_simd']}), "
      f"commit {env['commit'][:7]}{'' if env['tree_clean'] else ' (dirty tree)'}; "
      f"{rounds} rounds, medians of the per-round medians; C is curio's float_products path.")
EOF
