# A 2-fold x 3-image x 5-round experiment for the end-to-end tests. The test points
# datasets.tiny.path and output_dir at temporary directories with --set.
schema_version: 1
experiment: tiny
seed: 5
datasets:
  tiny: {generate: {split: standard, subset: test, count: 6, width: 120, height: 80}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 3, rounds: 5, recall_at: [1, 5], recognition_every: 2}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy+Context, type: entropy_context}
---set---
protocol.folds=3
policies.0.params.seed=7
datasets.tiny.path=/tmp/x
output_dir=out
