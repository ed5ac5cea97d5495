# experiments/ours_partial_paper.yaml: "Ours-Partial" of Table 1 as written: Mixed, with the
# visual system pre-trained on Standard's true labels before every fold, the paper's
# network of table1_paper.yaml asking.
#   curio-run experiments/ours_partial_paper.yaml
schema_version: 1
extends: table1.yaml
experiment: ours_partial_paper
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  mixed: {generate: {split: mixed, subset: test}}
evaluate: [mixed]
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision_pretraining: {dataset: standard_train, steps: 300, learning_rate: 3.0e-4}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
policies:
  - label: Ours-Partial
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - {label: curio net (partial), type: learned,
     params: {checkpoint: checkpoints/paper_written/learned.ckpt}}
  - {label: Entropy+Context (partial), type: entropy_context}
  - {label: Random (partial), type: random}
