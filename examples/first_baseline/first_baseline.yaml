# docs/tutorial.md: the new baseline beside two shipped ones, on a small rendered test set.
#   curio-run first_baseline.yaml        (results in results/first_baseline/)
schema_version: 1
experiment: first_baseline
seed: 2018
datasets:
  small: {generate: {split: standard, subset: test, count: 24, width: 240, height: 160}}
evaluate: [small]
protocol: {folds: 3, images_per_fold: 8, rounds: 20, recall_at: [5, 10, 20]}
vision: {type: blind}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Most uncertain, path: build/libcurio_policy_most_uncertain.so}
  - {label: Most uncertain (repeats refused), path: build/libcurio_policy_most_uncertain.so,
     params: {skip_refused: false}}
