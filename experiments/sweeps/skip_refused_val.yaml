# experiments/sweeps/skip_refused_val.yaml: does remembering the Oracle's refusals help?
# The Oracle answers a question by running its program on the true scene, so a question
# refused (ambiguous or invalid) on an image is refused again. With skip_refused a policy
# passes over such questions (the learned policy's greedy play: the next question in its
# order of preference; Entropy and Entropy+Context: draw again). Belief greedy always
# does. On the whole Standard *validation* split (6 folds of 50 images, T = 50) at two
# seeds: 12 folds per policy. Its table is in docs/history.md.
#   curio-run experiments/sweeps/skip_refused_val.yaml
schema_version: 1
experiment: skip_refused_val
seeds: [2018, 1]
datasets:
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Entropy, type: entropy}
  - {label: Entropy (skip_refused), type: entropy, params: {skip_refused: true}}
  - {label: Entropy+Context, type: entropy_context}
  - {label: Entropy+Context (skip_refused), type: entropy_context, params: {skip_refused: true}}
  - {label: Belief greedy, type: belief_greedy}
  - {label: Ours, type: learned, params: {checkpoint: ../checkpoints/learned.ckpt}}
  - {label: Ours (skip_refused), type: learned,
     params: {checkpoint: ../checkpoints/learned.ckpt, skip_refused: true}}
