# experiments/real_clevr_paper.yaml: the policies of Table 1 as written (table1_paper.yaml)
# on real CLEVR renders (curio-data import-clevr, then --set datasets.real_clevr.path=DIR).
#   curio-run experiments/real_clevr_paper.yaml --set datasets.real_clevr.path=DIR
schema_version: 1
extends: real_clevr.yaml
experiment: real_clevr_paper
protocol: {folds: 4, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50], fit_to_data: true,
           describe_asked_concept: true}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/paper_written/learned.ckpt}}
