# experiments/quick.yaml: a demonstration that runs in seconds (2 folds of 10 images).
schema_version: 1
experiment: quick
seed: 2018
datasets:
  standard_test: {generate: {split: standard, subset: test, count: 20}}
evaluate: [standard_test]
protocol: {folds: 2, images_per_fold: 10, rounds: 20, recall_at: [5, 10, 20]}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy+Context, type: entropy_context}
