# experiments/sweeps/ec_min_context_val.yaml: the sweep that chose Entropy+Context's
# min_context (0.7) on the Standard *validation* split, never on a test split: one slot per
# value, 4 folds of 50 images, T = 50, seed 2018 (the seed of curio-train's validation). Its
# table is in docs/history.md ("Entropy+Context threshold"), with the same sweep at seed 1.
#   curio-run experiments/sweeps/ec_min_context_val.yaml
#   curio-run experiments/sweeps/ec_min_context_val.yaml --set seed=1 --set experiment=ec_min_context_val_s1
schema_version: 1
experiment: ec_min_context_val
seed: 2018
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: "min_context 0.2", type: entropy_context, params: {min_context: 0.2}}
  - {label: "min_context 0.5", type: entropy_context, params: {min_context: 0.5}}
  - {label: "min_context 0.6", type: entropy_context, params: {min_context: 0.6}}
  - {label: "min_context 0.7", type: entropy_context, params: {min_context: 0.7}}
  - {label: "min_context 0.8", type: entropy_context, params: {min_context: 0.8}}
