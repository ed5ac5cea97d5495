# experiments/train_learned_paper_regime.yaml: trains curio's learned policy (Ours) in the
# paper's regime, with the visual system the paper's is like: generic frozen features of a
# small CNN (cnn_features, docs/vision.md) + one MLP per concept, the policy trained with
# the visual system it will be evaluated with. Otherwise as train_learned.yaml.
#   curio-train experiments/train_learned_paper_regime.yaml
schema_version: 1
extends: train_learned.yaml
experiment: train_learned_paper_regime
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 200
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_regime/learned.ckpt
