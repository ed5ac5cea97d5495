# experiments/sweeps/vision_zero_init_cnn_val.yaml: vision_zero_init_wide_val.yaml again for
# the paper regime's visual system (cnn_features, width 96): whether the heads' output layer
# starts at zero or at the MLP's random init, on the Standard *validation* split (24 folds,
# as vision_batch_size_cnn_val.yaml), by the mean R@50. Table 1 as written does not use the
# choice: the paper states a random initialisation (table1_paper.yaml).
#   curio-run experiments/sweeps/vision_zero_init_cnn_val.yaml
schema_version: 1
extends: vision_batch_size_cnn_val.yaml
experiment: vision_zero_init_cnn_val
sweep: {key: vision.params.zero_output_layer, values: [true, false], metric: R@50}
