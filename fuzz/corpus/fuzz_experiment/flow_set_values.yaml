schema_version: 1
experiment: flow_set
datasets:
  tiny: {generate: {split: standard, subset: test, count: 4, width: 96, height: 64}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 2, rounds: 4, recall_at: [2, 4], describe_asked_concept: true}
outputs: {tables: true, plots: false}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
---set---
protocol={folds: two, images_per_fold: 3}
policies=[{label: Ours, type: learned, params: {verify_below: 0.99, output_init: zero}}]
outputs.reference=missing_reference.yaml
