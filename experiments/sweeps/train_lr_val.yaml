# experiments/sweeps/train_lr_val.yaml: the training sweep that chooses the learned
# policy's Adam step size per episode, on the Standard *validation* split:
# train_learned.yaml's training (200 episodes, validated on 4 folds of 50 Standard val
# images) once per value, compared by the validation R@50 that picks each checkpoint.
# About 9 minutes per value on 2 cores.
#   curio-train experiments/sweeps/train_lr_val.yaml
# writes results/train_lr_val/sweep.md and one checkpoint per value beside it.
schema_version: 1
extends: ../train_learned.yaml
experiment: train_lr_val
sweep: {key: policies.0.params.learning_rate, values: [1.0e-3, 3.0e-3, 1.0e-2]}
