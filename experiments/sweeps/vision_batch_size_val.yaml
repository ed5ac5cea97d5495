# experiments/sweeps/vision_batch_size_val.yaml: the sweep that chooses the visual system's
# batch_size (rows per Adam step; 0 = every labelled row) on the Standard *validation*
# split, never on a test split: 4 folds of 50 images, T = 50, seed 2018. curio-run runs it
# once per value and writes results/vision_batch_size_val/sweep.md (docs/history.md).
#   curio-run experiments/sweeps/vision_batch_size_val.yaml
schema_version: 1
experiment: vision_batch_size_val
seed: 2018
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Entropy+Context, type: entropy_context}
  - {label: Ours, type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
sweep: {key: vision.params.batch_size, values: [16, 32, 64, 128, 0], metric: R@50}
