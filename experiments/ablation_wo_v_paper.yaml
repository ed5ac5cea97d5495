# experiments/ablation_wo_v_paper.yaml: "Ours w/o V" of Table 1 as written: the paper's
# network of table1_paper.yaml with a visual system that never learns (its heads stay at
# their random initialisation), and curio's network beside it.
#   curio-run experiments/ablation_wo_v_paper.yaml
schema_version: 1
extends: table1.yaml
experiment: ablation_wo_v_paper
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
vision_training: {enabled: false}
policies:
  - label: Ours w/o V
    type: learned
    params: {checkpoint: checkpoints/paper_written/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - {label: curio net w/o V, type: learned,
     params: {checkpoint: checkpoints/paper_written/learned.ckpt}}
