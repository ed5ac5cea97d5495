# experiments/sweeps/vision_batch_size_wide_val.yaml: vision_batch_size_val.yaml on the
# whole Standard *validation* split (6 folds of 50 images) at 4 seeds: 24 folds per value,
# so that a rare fold where the visual system goes wrong early shows up (its mean hides
# it; the worst fold and the spread do not). docs/history.md has its table.
#   curio-run experiments/sweeps/vision_batch_size_wide_val.yaml
schema_version: 1
extends: vision_batch_size_val.yaml
experiment: vision_batch_size_wide_val
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
seeds: [2018, 1, 2, 3]
