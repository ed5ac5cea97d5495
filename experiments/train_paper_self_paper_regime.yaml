# experiments/train_paper_self_paper_regime.yaml: the paper's appendix network with a self
# term in its graph convolutions, in the paper's regime: cnn_features (docs/vision.md) and
# the paper's episodes of 100 images, 400 of them.
# Its learning rate and gamma are its own, chosen on validation by
# sweeps/train_paper_lr_paper_regime_val.yaml and sweeps/train_paper_gamma_paper_regime_val.yaml
# (docs/learned_policy.md, "A fair trial of the paper's network"). Written out whole,
# not with extends:, so that the sweeps can extend it.
#   curio-train experiments/train_paper_self_paper_regime.yaml [--set seed=S --set policy_training.checkpoint=F]
schema_version: 1
experiment: train_paper_self_paper_regime
seed: 2018
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 2, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
oracle: {type: clevr}
policies:
  - label: Ours (paper net + self)
    type: learned
    # The paper network's learning rate and gamma, chosen on validation (sweeps/train_paper_*_paper_regime_val.yaml).
    params: {random_init: true, architecture: paper, spatial_inputs: false, self_weight: true,
             learning_rate: 1.0e-2, gamma: 0.5}
policy_training:
  policy: Ours (paper net + self)
  dataset: standard_train
  # 400: at 200 the sweeps' curves were still rising (docs/learned_policy.md).
  episodes: 400
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_regime/paper_self.ckpt
