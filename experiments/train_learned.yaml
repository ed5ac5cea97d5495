# experiments/train_learned.yaml: trains the learned question policy (paper Algorithm 2):
# episodes of images sampled from the Standard train split, the visual system reset at the
# start of each, one advantage actor-critic update of the policy at the end of each; the
# greedy policy is validated on the Standard val split and the best one is written to
# checkpoints/learned.ckpt (+ .json sidecar with the command, config and curves).
#   curio-train experiments/train_learned.yaml            (docs/learned_policy.md: wall time)
#   curio-train experiments/train_learned.yaml --resume   (continues a killed run exactly)
schema_version: 1
experiment: train_learned
seed: 2018
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 2, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Ours, type: learned, params: {random_init: true}}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 200
  # The paper's episodes have 100 images; 50 (the length of an evaluation fold) gives the
  # same 200 updates in half the time: 33 minutes on this 2-core machine (the checkpoint's
  # run, docs/learned_policy.md). --set policy_training.images_per_episode=100 runs the paper's setting.
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/learned.ckpt
