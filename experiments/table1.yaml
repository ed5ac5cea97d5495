# experiments/table1.yaml: the paper's Table 1 - every policy on the Standard, Novel and
# Mixed test sets (600 images each, 12 folds of 50, T = 50), rendered on first use.
schema_version: 1
experiment: table1
seed: 2018
datasets:
  standard: {generate: {split: standard, subset: test}}
  novel: {generate: {split: novel, subset: test}}
  mixed: {generate: {split: mixed, subset: test}}
evaluate: [standard, novel, mixed]
outputs: {reference: paper_table1.yaml}   # the paper's numbers beside curio's in report.html
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50]}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
# Frozen pixel features of each box + one MLP per concept, reset at every fold.
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  # The two baselines with a memory of the Oracle's refusals (not in the paper; chosen on
  # validation: sweeps/skip_refused_val.yaml, docs/history.md).
  - {label: Entropy (skip_refused), type: entropy, params: {skip_refused: true}}
  - {label: Entropy+Context (skip_refused), type: entropy_context, params: {skip_refused: true}}
  - {label: Belief greedy, type: belief_greedy}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
  # "Ours" is the paper's agent: its appendix network exactly; "Ours + self" adds a self
  # term to its graph convolutions (docs/learned_policy.md: the exact one over-smooths);
  # "curio net" (above) is curio's own network, a row of its own, never standing in for Ours.
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - label: Ours + self
    type: learned
    params: {checkpoint: checkpoints/paper_self.ckpt, architecture: paper,
             spatial_inputs: false, self_weight: true}
  # - {label: My baseline, path: ../build/libcurio_policy_mine.so}
