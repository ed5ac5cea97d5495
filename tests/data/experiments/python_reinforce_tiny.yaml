# SPDX-License-Identifier: MIT
# curio-train on the PyTorch example (examples/python/reinforce_torch.py), for tests/python:
# blind vision (every entry starts unknown), short dialogs on small renders. The untrained
# network is uniform over every entry and its greedy choice is always the first one; a few
# episodes teach it to ask about entries it does not know yet. The test points the dataset
# paths, output_dir and both checkpoint paths at temporary directories with --set.
schema_version: 1
experiment: python_reinforce_tiny
seed: 3
datasets:
  tiny_train: {generate: {split: standard, subset: train, count: 20, width: 96, height: 64}}
  tiny_val: {generate: {split: standard, subset: val, count: 10, width: 96, height: 64}}
evaluate: [tiny_val]
protocol: {folds: 2, images_per_fold: 5, rounds: 10, recall_at: [10]}
vision: {type: blind}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Untrained, type: python,
     params: {file: ../../../examples/python/reinforce_torch.py, class: Reinforce}}
  - {label: Trained, type: python,
     params: {file: ../../../examples/python/reinforce_torch.py, class: Reinforce,
              checkpoint: reinforce_tiny.ckpt}}
policy_training:
  policy: Untrained
  dataset: tiny_train
  episodes: 6
  images_per_episode: 5
  validation_dataset: tiny_val
  validate_every: 3
  validation_folds: 2
  validation_images_per_fold: 5
  checkpoint: reinforce_tiny.ckpt
