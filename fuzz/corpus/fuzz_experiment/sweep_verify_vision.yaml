# experiments/sweeps/verify_vision_val.yaml: can curio's network reach its question bound by
# checking the visual system's beliefs? On Table 1's test sets curio net ends 1.3 / 2.0 /
# 3.1 points below its bound at R@50, with 0.9 / 1.4 / 2.0% of the entries wrong
# (scripts/analysis/dialogs.py): one-hot beliefs of f_v that count as known, so no
# question checks them, while the bound counts them as correctable. With verify_below: c
# the greedy network asks about f_v's unconfirmed beliefs whose confidence is below c,
# least confident first, before the last unknown entry (which ends an all_known dialog).
# f_v sets a belief one-hot only above its threshold (at least 0.9), so c runs from 0.95
# to 1 (every such belief). On the whole Standard *validation* split (6 folds of 50 images,
# T = 50) at two seeds: 12 folds per row. Its table is in docs/learned_policy.md.
#   curio-run experiments/sweeps/verify_vision_val.yaml
schema_version: 1
experiment: verify_vision_val
seeds: [2018, 1]
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Belief greedy, type: belief_greedy}
  - {label: curio net, type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
  - {label: curio net (verify_below 0.95), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, verify_below: 0.95}}
  - {label: curio net (verify_below 0.99), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, verify_below: 0.99}}
  - {label: curio net (verify_below 0.999), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, verify_below: 0.999}}
  - {label: curio net (verify_below 1), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, verify_below: 1}}
  - {label: curio net (verify_below 1 + skip_refused), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, verify_below: 1, skip_refused: true}}
