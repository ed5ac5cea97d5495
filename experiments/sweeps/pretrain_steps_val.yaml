# experiments/sweeps/pretrain_steps_val.yaml: the sweep that chooses Ours-Partial's
# pre-training schedule (vision_pretraining.steps Adam steps on the Standard train split's true labels)
# on the Mixed *validation* split, never on Mixed test: 4 folds of 50 images, T = 50.
# pretrain_lr_val.yaml sweeps the step size the same way.
#   curio-run experiments/sweeps/pretrain_steps_val.yaml
schema_version: 1
experiment: pretrain_steps_val
seed: 2018
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  mixed_val: {generate: {split: mixed, subset: val}}
evaluate: [mixed_val]
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision_pretraining: {dataset: standard_train, steps: 300, learning_rate: 1.0e-3}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Ours-Partial, type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
  - {label: Entropy+Context (partial), type: entropy_context}
sweep: {key: pretrain.steps, values: [100, 300, 1000], metric: R@50}
