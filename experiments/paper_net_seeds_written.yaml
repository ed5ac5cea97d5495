# experiments/paper_net_seeds_written.yaml: the three trainings of the paper's network as
# written (train_paper_written.yaml at seeds 2018, 2019, 2020) on the three test splits, in
# the configuration of table1_paper.yaml, beside Entropy+Context: how much the result
# depends on the training seed.
#   curio-run experiments/paper_net_seeds_written.yaml
schema_version: 1
extends: table1.yaml
experiment: paper_net_seeds_written
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
policies:
  - {label: Entropy+Context, type: entropy_context}
  - label: Ours (seed 2018)
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours (seed 2019)
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper_seed2019.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours (seed 2020)
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper_seed2020.ckpt, architecture: paper,
             spatial_inputs: false}
