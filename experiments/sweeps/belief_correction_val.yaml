# experiments/sweeps/belief_correction_val.yaml: does questioning the visual system's
# beliefs help? On the Standard *validation* split (4 folds of 50 images, T = 50), once per
# dialog-end rule: all_known (a dialog ends when every entry is one-hot, so a wrong visual
# belief is never checked) and all_confirmed (it ends when the Oracle has answered for
# every entry). Each policy is there with and without belief correction: Entropy and
# Entropy+Context with question_vision (an entry from f_v is weighed by the entropy of the
# visual belief it came from), and the learned policy trained for it
# (train_correcting.yaml: mask answered, source_input). Its table is in docs/history.md.
#   curio-run experiments/sweeps/belief_correction_val.yaml
schema_version: 1
experiment: belief_correction_val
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
  - {label: Entropy+Context (question_vision), type: entropy_context,
     params: {question_vision: true}}
  - {label: Belief greedy, type: belief_greedy}
  - {label: Ours, type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
  - label: Ours (correcting)
    type: learned
    params: {checkpoint: ../checkpoints/correcting.ckpt, mask: answered, source_input: true}
sweep: {key: protocol.dialog_end, values: [all_known, all_confirmed], metric: R@50}
