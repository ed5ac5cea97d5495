# experiments/fig4.yaml: the paper's Figure 4 and its appendix figures - recognition curves
# per test set, question type by round, recall and dialog length by number of objects,
# reply kinds by number of objects, the bottom-up / top-down share and dialog length over
# the episode. Every panel is drawn by the report from the per-fold CSVs.
schema_version: 1
experiment: fig4
seed: 2018
datasets:
  standard: {generate: {split: standard, subset: test}}
  novel: {generate: {split: novel, subset: test}}
  mixed: {generate: {split: mixed, subset: test}}
evaluate: [standard, novel, mixed]
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           recognition_every: 5}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  - {label: Belief greedy, type: belief_greedy}
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
