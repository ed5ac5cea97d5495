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
sweep: {key: policies.0.params.learning_rate, values: [1.0e-3, 3.0e-3, 1.0e-2]}
