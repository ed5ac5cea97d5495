# experiments/train_learned_written.yaml: curio's network ("curio net") trained in the
# configuration of Table 1 as written (train_paper_written.yaml: heads from a random
# initialisation, every known slot described), so that the table compares the two networks
# in one configuration. Otherwise as train_learned_paper_regime.yaml.
#   curio-train experiments/train_learned_written.yaml
schema_version: 1
extends: train_learned.yaml
experiment: train_learned_written
protocol: {folds: 2, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 200
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_written/learned.ckpt
