schema_version: 1
experiment: tiny
seed: 5
seed: 6
datasets:
  tiny: {generate: {split: standard, subset: test, count: 6, width: 120, height: 80}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 3, rounds: 5, recall_at: [1, 5], recognition_every: 2}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy+Context, type: entropy_context}
