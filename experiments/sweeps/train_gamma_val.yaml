# experiments/sweeps/train_gamma_val.yaml: the training sweep that chooses the learned
# policy's discount gamma of rewards within a dialog, on the Standard *validation*
# split: train_learned.yaml's training (200 episodes, validated on 4 folds of 50 Standard
# val images) once per value, compared by the validation R@50 that picks each checkpoint.
# About 9 minutes per value on 2 cores.
#   curio-train experiments/sweeps/train_gamma_val.yaml
# writes results/train_gamma_val/sweep.md and one checkpoint per value beside it.
schema_version: 1
extends: ../train_learned.yaml
experiment: train_gamma_val
sweep: {key: policies.0.params.gamma, values: [0.5, 0.9, 0.99]}
