# experiments/ablation_wo_v_paper_regime.yaml: "Ours w/o V" in the paper's regime: the
# policy trained with cnn_features, evaluated with a visual system that never learns.
#   curio-run experiments/ablation_wo_v_paper_regime.yaml
schema_version: 1
extends: table1.yaml
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
experiment: ablation_wo_v_paper_regime
vision_training: {enabled: false}
policies:
  - label: Ours w/o V
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net w/o V, type: learned, params: {checkpoint: checkpoints/paper_regime/learned.ckpt}}
