# experiments/table1_paper_regime.yaml: Table 1 in the paper's regime. The same rows,
# splits and protocol as table1.yaml, but the visual system is like the paper's: generic
# frozen features of a small CNN learned without labels elsewhere (cnn_features, width 96,
# chosen on validation by sweeps/cnn_width_val.yaml; docs/vision.md) with one MLP per
# concept, and every learned policy trained with it (train_*_paper_regime.yaml). Ours w/o V
# is ablation_wo_v_paper_regime.yaml; the question bound is a row of every table.
#   curio-run experiments/table1_paper_regime.yaml
schema_version: 1
extends: table1.yaml
experiment: table1_paper_regime
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  - {label: Entropy (skip_refused), type: entropy, params: {skip_refused: true}}
  - {label: Entropy+Context (skip_refused), type: entropy_context, params: {skip_refused: true}}
  - {label: Belief greedy, type: belief_greedy}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/paper_regime/learned.ckpt}}
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours + self
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper_self.ckpt, architecture: paper,
             spatial_inputs: false, self_weight: true}
