# A small training run of the learned policy for the end-to-end tests: blind vision, small
# renders, short dialogs. The tests point the dataset paths, output_dir and both checkpoint
# paths at temporary directories with --set (policies.1 evaluates what train: wrote).
schema_version: 1
experiment: learned_tiny
seed: 3
datasets:
  tiny_train: {generate: {split: standard, subset: train, count: 40, width: 96, height: 64}}
  tiny_val: {generate: {split: standard, subset: val, count: 20, width: 96, height: 64}}
evaluate: [tiny_val]
protocol: {folds: 2, images_per_fold: 10, rounds: 20, recall_at: [5, 20]}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Untrained, type: learned, params: {random_init: true}}
  - {label: Trained, type: learned, params: {checkpoint: learned_tiny.ckpt}}
policy_training:
  policy: Untrained
  dataset: tiny_train
  episodes: 40
  images_per_episode: 10
  validation_dataset: tiny_val
  validate_every: 10
  validation_folds: 2
  validation_images_per_fold: 10
  checkpoint: learned_tiny.ckpt
