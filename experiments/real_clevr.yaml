# experiments/real_clevr.yaml: every policy on real CLEVR v1.0 renders (paper section 5.3,
# "Transferring to Realistic Environment"; the learned policy was trained on curio's own
# Standard renders). Import the renders first, then point the dataset at them, e.g. with the
# 30 real renders in data/clevr-real (data/README.md):
#   curio-data import-clevr --scenes data/clevr-real/scenes.json \
#       --images data/clevr-real/images --out DIR
#   curio-run experiments/real_clevr.yaml --set datasets.real_clevr.path=DIR
# (DIR absolute, or relative to experiments/; --out data/real_clevr from the repository root
# matches the default path below and needs no --set). Any CLEVR v1.0 scene file and its
# images import the same way. With fewer than 200 images each of the 4 folds gets a quarter
# of them (fit_to_data); the 30 renders in data/clevr-real give 4 folds of 7.
schema_version: 1
experiment: real_clevr
seed: 2018
datasets:
  real_clevr: {path: ../data/real_clevr, schema: clevr}
evaluate: [real_clevr]
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50], fit_to_data: true}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  - {label: Entropy (skip_refused), type: entropy, params: {skip_refused: true}}
  - {label: Entropy+Context (skip_refused), type: entropy_context, params: {skip_refused: true}}
  - {label: Belief greedy, type: belief_greedy}
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
