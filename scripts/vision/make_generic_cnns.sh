#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Rebuilds the shipped generic feature networks experiments/models/cnn_w<W>.onnx (and their
# .json recipes) from nothing but curio itself and Debian's python3-torch:
#   1. renders the Standard *train* split (900 images, seed 2018: the split train_learned.yaml
#      trains on; no evaluation or validation split is ever shown to the network),
#   2. cuts every box into a 32 x 32 square crop, without labels (curio-vision crops),
#   3. trains one auto-encoder per width (scripts/vision/train_generic_cnn.py, one CPU thread,
#      so the same inputs give the same bytes).
# About 4 minutes per width on one core. The width that the experiments use is chosen on
# validation by experiments/sweeps/cnn_width_val.yaml (docs/vision.md).
#   scripts/vision/make_generic_cnns.sh [WIDTH ...]      (default: every shipped width)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
bin="${CURIO_BUILD_DIR:-$root/build}/bin"
work="${CURIO_CNN_WORK:-$(mktemp -d "${TMPDIR:-/tmp}/curio-cnn.XXXXXX")}"
widths=("$@")
[ ${#widths[@]} -gt 0 ] || widths=(4 8 16 32 64 80 96 128 256)
command -v /usr/bin/python3 >/dev/null && /usr/bin/python3 -c 'import torch, onnx' 2>/dev/null || {
  echo "make_generic_cnns: needs Debian's python3-torch and python3-onnx (apt-get install python3-torch python3-onnx)" >&2
  exit 1
}
[ -d "$work/standard_train" ] ||
  "$bin/curio-data" generate --split standard --subset train --count 900 --seed 2018 --out "$work/standard_train"
[ -f "$work/standard_train_crops32.bin" ] ||
  "$bin/curio-vision" crops --data "$work/standard_train" --size 32 --out "$work/standard_train_crops32.bin"
cd "$work"
for w in "${widths[@]}"; do
  /usr/bin/python3 "$root/scripts/vision/train_generic_cnn.py" --crops standard_train_crops32.bin \
    --width "$w" --epochs 20 --out "$root/experiments/models/cnn_w$w.onnx"
done
