#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# tests/analysis: runs a tiny experiment and a tiny sweep with the built curio-run, then the
# analysis scripts on their results, and checks what they print against the files.
#   run_analysis_test.sh BIN_DIR SOURCE_DIR PYTHON3
set -euo pipefail
bin="$1" src="$2" py="$3"
work="$(mktemp -d "${TMPDIR:-/tmp}/curio-analysis.XXXXXX")"
trap 'rm -rf "$work"' EXIT
export CURIO_CACHE_DIR="$work/cache"
fail() { echo "analysis test: $*" >&2; exit 1; }

"$bin/curio-run" "$src/tests/data/experiments/tiny.yaml" --quiet \
  --set datasets.tiny.path="$work/data" --set output_dir="$work/out"
run="$work/out/tiny"
table="$("$py" "$src/scripts/analysis/dialogs.py" "$run")"
echo "$table"
# Refused questions of Random: the rows whose answer_kind is a refusal, counted here too.
refused=$(cat "$run"/random/tiny/fold_0?.csv | grep -c -E ',(ambiguous|invalid)_question,' || true)
echo "$table" | grep -q "^| Random | tiny | $refused (" || fail "Random's refusals are not $refused"
json="$("$py" "$src/scripts/analysis/dialogs.py" "$run" --policy Random --json)"
"$py" - "$json" <<'PY' || fail "dialogs.py --json is inconsistent"
import json, sys
t = json.loads(sys.argv[1])
assert t["folds"] == 2 and t["images"] == 6, t
assert 0 <= t["unknown"] + t["wrong"] <= t["entries"], t
assert t["images_short"] == t["short_at_bound"] + t["short_below_bound"], t
assert t["bound_gap"] >= -1e-9, t  # blind vision: the bound is exact, no policy beats it
assert t["wrong_vision"] + t["wrong_answer"] == t["wrong"], t
assert t["wrong_vision"] == 0, t  # blind vision sets no belief
assert 0 <= t["unused_rounds"] <= t["images"] * 5, t  # T = 5
PY
sources="$("$py" "$src/scripts/analysis/dialogs.py" "$run" --sources)"
echo "$sources" | grep -q "^| Random | tiny | 0.00 | " ||
  fail "dialogs.py --sources: Random's wrong entries from f_v must be 0.00 under blind vision"
"$py" "$src/scripts/analysis/dialogs.py" "$run" --policy Nobody >/dev/null 2>&1 &&
  fail "an unknown policy must fail"

# paper_diff.py: curio's cells beside a reference, and their median absolute difference.
printf 'rows:\n  Random:\n    tiny: {R@1: 10.0, R@5: 20.0, AUC: 0.5}\n' >"$work/ref.yaml"
diff_out="$("$py" "$src/scripts/analysis/paper_diff.py" --reference "$work/ref.yaml" "$run" --json)"
"$py" - "$diff_out" "$run/summary.json" <<'PY' || fail "paper_diff.py disagrees with summary.json"
import json, statistics, sys
out = json.loads(sys.argv[1])
got = {r["metric"]: 100 * r["mean"] for r in json.load(open(sys.argv[2]))["results"]
       if r["policy"] == "Random"}
want = statistics.median([abs(got["R@1"] - 10), abs(got["R@5"] - 20), abs(got["AUC"] - 50)])
assert out["cells"] == 3 and abs(out["median_abs_difference"] - want) < 1e-9, (out, want)
PY

"$bin/curio-run" "$src/tests/data/experiments/sweep_tiny.yaml" --quiet \
  --set datasets.tiny.path="$work/data_val" --set output_dir="$work/sweep"
choice="$("$py" "$src/scripts/analysis/calibration.py" "$work/sweep/sweep_tiny" --split tiny \
  --metrics R@1 R@5 --paper 10 20)" || fail "calibration.py failed"
echo "$choice"
echo "$choice" | grep -q '^chosen: min_context_0\.[29] (max abs difference' || fail "no choice"
echo "analysis test: ok"
