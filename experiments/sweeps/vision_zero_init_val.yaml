# experiments/sweeps/vision_zero_init_val.yaml: the sweep that chooses whether the visual
# heads' output layers start at zero (uniform beliefs until they have learned) or keep the
# MLP's random init, on the Standard *validation* split: 4 folds of 50 images, T = 50.
#   curio-run experiments/sweeps/vision_zero_init_val.yaml
schema_version: 1
extends: vision_batch_size_val.yaml
experiment: vision_zero_init_val
sweep: {key: vision.params.zero_output_layer, values: [true, false], metric: R@50}
