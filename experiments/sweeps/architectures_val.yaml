# experiments/sweeps/architectures_val.yaml: the learned policy's networks against
# Entropy+Context on the Standard *validation* split (the split curio-train validates on: the
# same 4 folds of 50 images, T = 50), never on a test split. Its table is in
# docs/history.md ("Networks, on validation").
#   curio-run experiments/sweeps/architectures_val.yaml
schema_version: 1
experiment: architectures_val
seed: 2018
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Entropy+Context, type: entropy_context}
  - {label: "Ours (curio net)", type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
  - label: "Ours (paper net)"
    type: learned
    params: {checkpoint: ../checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - label: "Ours (paper net + self)"
    type: learned
    params: {checkpoint: ../checkpoints/paper_self.ckpt, architecture: paper,
             spatial_inputs: false, self_weight: true}
