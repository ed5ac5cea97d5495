# experiments/train_paper_paper_regime.yaml: the paper's appendix network in the paper's
# regime: cnn_features (docs/vision.md) and the paper's episodes of 100 images, 200 of them.
# Its learning rate and gamma are its own, chosen on validation by
# sweeps/train_paper_lr_paper_regime_val.yaml and sweeps/train_paper_gamma_paper_regime_val.yaml
# (docs/learned_policy.md, "A fair trial of the paper's network").
#   curio-train experiments/train_paper_paper_regime.yaml [--set seed=S --set train.checkpoint=F]
schema_version: 1
extends: train_learned.yaml
experiment: train_paper_paper_regime
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false}
train:
  policy: Ours (paper net)
  dataset: standard_train
  episodes: 200
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_regime/paper.ckpt
