# A training sweep for the end-to-end tests: learned_tiny.yaml's training once per value of
# the policy's discount gamma (runs in <output_dir>/train_sweep_tiny/gamma_<v>_training/).
schema_version: 1
extends: learned_tiny.yaml
experiment: train_sweep_tiny
sweep: {key: policies.0.params.gamma, values: [0.5, 0.9]}
