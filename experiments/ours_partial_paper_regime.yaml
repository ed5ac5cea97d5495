# experiments/ours_partial_paper_regime.yaml: "Ours-Partial" in the paper's regime: Mixed,
# with the cnn_features visual system pre-trained on Standard's true labels (as
# ours_partial.yaml, with its validation-chosen pre-training; written out, as extends is one
# level).
#   curio-run experiments/ours_partial_paper_regime.yaml
schema_version: 1
extends: table1.yaml
experiment: ours_partial_paper_regime
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  mixed: {generate: {split: mixed, subset: test}}
evaluate: [mixed]
vision_pretraining: {dataset: standard_train, steps: 300, learning_rate: 3.0e-4}
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policies:
  - label: Ours-Partial
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net (partial), type: learned, params: {checkpoint: checkpoints/paper_regime/learned.ckpt}}
  - {label: Entropy+Context (partial), type: entropy_context}
  - {label: "Entropy+Context (partial, skip_refused)", type: entropy_context,
     params: {skip_refused: true}}
  - {label: Random (partial), type: random}
