#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Checks that two builds of curio compute the same bytes, for a refactor that must change
# none (issue 20's byte checks): experiments/quick.yaml with BG + Entropy+Context and with
# the learned policy, and a 4-episode curio-train of experiments/train_learned.yaml. Every
# result file must be identical; manifest.json, run.json and the checkpoint's sidecar may
# differ (they record times, paths, the code and the command), and are listed.
#
#   scripts/compare-builds.sh --old DIR [--old-tree DIR] [--new DIR] [--out DIR]
#
#   --old DIR       the other build: a folder with bin/ and plugins/ (a build folder, or a
#                   copy of one: cp -a build/bin build/plugins DIR/)
#   --old-tree DIR  that build's source tree, whose experiment files it reads (default: this
#                   one; give it when the file format changed, e.g. a git worktree of the commit)
#   --new DIR       this build (default: build/)
#   --out DIR       where both runs go (default: a fresh temporary folder)
# Exit 0 when every result file is identical, 1 otherwise.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
old="" old_tree="$root" new="$root/build" out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --old) old="${2:?--old needs a folder}"; shift 2 ;;
    --old-tree) old_tree="${2:?--old-tree needs a folder}"; shift 2 ;;
    --new) new="${2:?--new needs a folder}"; shift 2 ;;
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    -h|--help) sed -n '3,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "compare-builds: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for b in "$old" "$new"; do
  if [ -z "$b" ] || [ ! -x "$b/bin/curio-run" ] || [ ! -x "$b/bin/curio-train" ]; then
    echo "compare-builds: '$b' has no bin/curio-run and bin/curio-train (see --help)" >&2
    exit 2
  fi
done
out="${out:-$(mktemp -d "${TMPDIR:-/tmp}/curio-compare.XXXXXX")}"
mkdir -p "$out"
status=0
# Every file of two results folders but the records, compared byte for byte.
compare() {
  local name="$1" a="$out/$1-old" b="$out/$1-new" differ
  differ=$(diff -rq "$a" "$b" | grep -v -E '/(manifest|run)\.json |\.ckpt\.json ' || true)
  if [ -n "$differ" ]; then
    echo "compare-builds: $name: result files differ:"; echo "$differ"; status=1
  else
    echo "compare-builds: $name: every result file identical ($(find "$b" -type f | wc -l) files)"
  fi
}
run_both() {  # run_both NAME TOOL FILE-RELATIVE-TO-experiments/ ARGS...
  local name="$1" tool="$2" file="$3"; shift 3
  (cd "$old_tree" && "$old/bin/$tool" "experiments/$file" --quiet "${@//@OUT@/$out/$name-old}")
  (cd "$root" && "$new/bin/$tool" "experiments/$file" --quiet "${@//@OUT@/$out/$name-new}")
  compare "$name"
}
run_both quick curio-run quick.yaml --set output_dir=@OUT@ \
  --set policies.0.type=belief_greedy --set policies.0.label=BG
run_both learned curio-run quick.yaml --set output_dir=@OUT@ --set policies.0.type=learned \
  --set policies.0.label=Ours --set policies.0.params.checkpoint=checkpoints/learned.ckpt
# The training section's name as each tree's file spells it (train: before issue 20).
section() { grep -q '^policy_training:' "$1/experiments/train_learned.yaml" && echo policy_training || echo train; }
train_args() {
  local p="$1" o="$2"
  echo "--set $p.episodes=4 --set $p.images_per_episode=5 --set $p.validate_every=2" \
       "--set $p.validation_folds=2 --set $p.validation_images_per_fold=5" \
       "--set protocol.rounds=10 --set protocol.recall_at=[5,10] --threads 2 --allow-dirty" \
       "--set $p.checkpoint=$o/l.ckpt --set output_dir=$o"
}
# shellcheck disable=SC2046
(cd "$old_tree" && "$old/bin/curio-train" experiments/train_learned.yaml --quiet \
   $(train_args "$(section "$old_tree")" "$out/train-old"))
# shellcheck disable=SC2046
(cd "$root" && "$new/bin/curio-train" experiments/train_learned.yaml --quiet \
   $(train_args "$(section "$root")" "$out/train-new"))
compare train
sha256sum "$out/train-old/l.ckpt" "$out/train-new/l.ckpt"
echo "compare-builds: runs in $out"
exit $status
