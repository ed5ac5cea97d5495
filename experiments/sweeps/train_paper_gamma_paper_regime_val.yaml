# experiments/sweeps/train_paper_gamma_paper_regime_val.yaml: the paper network's own
# discount gamma in the paper's regime (cnn_features, episodes of 100 images), on the
# Standard *validation* split, at the learning rate train_paper_lr_paper_regime_val.yaml
# chose (set in train_paper_paper_regime.yaml), as sweeps/train_gamma_val.yaml chose curio's
# network's.
#   curio-train experiments/sweeps/train_paper_gamma_paper_regime_val.yaml
schema_version: 1
extends: ../train_paper_paper_regime.yaml
experiment: train_paper_gamma_paper_regime_val
# Paths in an extended file resolve against this file: the network is named again.
vision: {type: cnn_features, params: {model: ../models/cnn_w96.onnx}}
sweep: {key: policies.0.params.gamma, values: [0.5, 0.9, 0.99]}
