# experiments/sweeps/train_paper_gamma_paper_regime_val.yaml: the paper network's own
# discount gamma in the paper's regime (cnn_features, episodes of 100 images), on the
# Standard *validation* split, as sweeps/train_gamma_val.yaml chose curio's network's. It ran
# beside the learning-rate sweep, so at curio's network's rate, 3e-3 (its gamma 0.5 run is
# also the learning-rate sweep's 3e-3 point).
#   curio-train experiments/sweeps/train_paper_gamma_paper_regime_val.yaml
schema_version: 1
extends: ../train_paper_paper_regime.yaml
experiment: train_paper_gamma_paper_regime_val
# Paths in an extended file resolve against this file: the network is named again.
vision: {type: cnn_features, params: {model: ../models/cnn_w96.onnx}}
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false, learning_rate: 3.0e-3}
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
sweep: {key: policies.0.params.gamma, values: [0.5, 0.9, 0.99]}
