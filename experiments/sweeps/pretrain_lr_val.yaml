# experiments/sweeps/pretrain_lr_val.yaml: Ours-Partial's pre-training step size, chosen on
# the Mixed *validation* split like pretrain_steps_val.yaml (which it extends).
#   curio-run experiments/sweeps/pretrain_lr_val.yaml
schema_version: 1
extends: pretrain_steps_val.yaml
experiment: pretrain_lr_val
sweep: {key: pretrain.learning_rate, values: [3.0e-4, 1.0e-3, 3.0e-3], metric: R@50}
