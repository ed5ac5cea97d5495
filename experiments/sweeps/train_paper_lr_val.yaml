# experiments/sweeps/train_paper_lr_val.yaml: the paper network's own learning rate in
# today's regime (clevr_features), chosen on the Standard *validation* split by the best
# validation R@50 of each training. Its budget is the one curio's network was tuned with
# (sweeps/train_lr_val.yaml: 200 episodes of 50 images, 4 validation folds of 50), at the
# gamma curio's network uses (0.5). sweeps/train_paper_gamma_val.yaml tunes gamma beside it;
# the final trainings (train_paper.yaml, 3 seeds) run the paper's episodes of 100 images.
# About 9 minutes per value on one thread.
#   curio-train experiments/sweeps/train_paper_lr_val.yaml
schema_version: 1
# train_paper.yaml itself extends train_learned.yaml (one level only): the network is named here.
extends: ../train_learned.yaml
experiment: train_paper_lr_val
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false, gamma: 0.5}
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
sweep: {key: policies.0.params.learning_rate, values: [1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2]}
