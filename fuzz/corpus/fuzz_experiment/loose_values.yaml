schema_version: 1
experiment: tiny
seed: "5"
protocol_note: ~
datasets:
  tiny: {generate: {split: standard, subset: test, count: 6, width: 120, height: 80}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 3, rounds: 5, recall_at: [5, 5], threshold_floor: .inf, recognition_every: 2}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy+Context, type: entropy_context}
