# experiments/sweeps/vision_batch_size_cnn_val.yaml: vision_batch_size_wide_val.yaml again for
# the paper regime's visual system (cnn_features, width 96), which that sweep never saw: the
# heads' mini-batch size, on the Standard *validation* split, 6 folds of 50 images at four
# seeds, T = 50, by the mean R@50 of Entropy+Context and curio's network trained with it.
#   curio-run experiments/sweeps/vision_batch_size_cnn_val.yaml
schema_version: 1
experiment: vision_batch_size_cnn_val
seeds: [2018, 1, 2, 3]
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: cnn_features, params: {model: ../models/cnn_w96.onnx}}
oracle: {type: clevr}
policies:
  - {label: Entropy+Context, type: entropy_context}
  - {label: Ours, type: learned, params: {checkpoint: ../checkpoints/paper_regime/learned.ckpt}}
sweep: {key: vision.params.batch_size, values: [16, 32, 64, 128, 0], metric: R@50}
