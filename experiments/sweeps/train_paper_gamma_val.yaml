# experiments/sweeps/train_paper_gamma_val.yaml: the paper network's own discount in today's
# regime (clevr_features), chosen on the Standard *validation* split by the best validation
# R@50 of each training, at the learning rate curio's network uses (3e-3) and with the
# budget it was tuned with (sweeps/train_gamma_val.yaml: 200 episodes of 50 images).
# Its 0.5 point is the same training as sweeps/train_paper_lr_val.yaml's 3e-3 point.
# About 9 minutes per value on one thread.
#   curio-train experiments/sweeps/train_paper_gamma_val.yaml
schema_version: 1
# train_paper.yaml itself extends train_learned.yaml (one level only): the network is named here.
extends: ../train_learned.yaml
experiment: train_paper_gamma_val
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false, learning_rate: 3.0e-3}
policy_training:  # curio's network's sweep budget (train_learned.yaml's training)
  policy: Ours (paper net)
  dataset: standard_train
  episodes: 200
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: ../checkpoints/paper.ckpt
sweep: {key: policies.0.params.gamma, values: [0.5, 0.9, 0.99]}
