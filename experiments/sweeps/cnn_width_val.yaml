# experiments/sweeps/cnn_width_val.yaml: the calibration of the paper-regime visual system
# (cnn_features, docs/vision.md). Its one knob is the feature width of the generic network
# (experiments/models/cnn_w<W>.onnx, trained by scripts/vision/train_generic_cnn.py). The
# width is chosen on the Standard *validation* split, by Random alone, as the one that
# brings Random's R@10 and R@50 closest to the paper's 28.3 and 59.4 (the smallest of the
# two differences' maximum); no other row calibrates it. Every image of the split (6 folds
# of 50), T = 50, at two seeds.
#   curio-run experiments/sweeps/cnn_width_val.yaml
#   scripts/analysis/calibration.py results/cnn_width_val      (the choice, as a table)
schema_version: 1
experiment: cnn_width_val
seeds: [2018, 2019]
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: cnn_features, params: {model: ../models/cnn_w16.onnx}}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
sweep:
  key: vision.params.model
  values: [../models/cnn_w4.onnx, ../models/cnn_w8.onnx, ../models/cnn_w16.onnx,
           ../models/cnn_w32.onnx, ../models/cnn_w64.onnx, ../models/cnn_w80.onnx,
           ../models/cnn_w96.onnx, ../models/cnn_w128.onnx, ../models/cnn_w256.onnx]
  metric: R@50
