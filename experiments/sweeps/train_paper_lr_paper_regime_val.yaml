# experiments/sweeps/train_paper_lr_paper_regime_val.yaml: the paper network's own learning
# rate in the paper's regime (cnn_features, episodes of 100 images), chosen on the Standard
# *validation* split by the best validation R@50 of each training, as
# sweeps/train_lr_val.yaml chose curio's network's. curio-train runs one training per value.
#   curio-train experiments/sweeps/train_paper_lr_paper_regime_val.yaml
schema_version: 1
extends: ../train_paper_paper_regime.yaml
experiment: train_paper_lr_paper_regime_val
# Paths in an extended file resolve against this file: the network is named again.
vision: {type: cnn_features, params: {model: ../models/cnn_w96.onnx}}
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false, gamma: 0.5}
policy_training:  # the sweeps' budget: 200 episodes (the final trainings run 400)
  policy: Ours (paper net)
  dataset: standard_train
  episodes: 200
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: ../checkpoints/paper_regime/paper.ckpt
sweep: {key: policies.0.params.learning_rate, values: [1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2]}
