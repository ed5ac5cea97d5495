# experiments/table1_paper.yaml: Table 1 as the paper wrote it. The paper regime's generic
# visual system (cnn_features: frozen features of a small CNN learned without labels, one
# MLP per concept; docs/vision.md), its width calibrated again with this file's settings
# (128: sweeps/cnn_width_written_val.yaml, Random alone on validation), with every setting
# the paper states read literally
# (docs/decisions.md lists each, with the paper's sentence):
#   - the heads start every fold from a random initialisation (zero_output_layer: false);
#   - the target's description fills every attribute slot the memory holds, the asked
#     concept's too (protocol.describe_asked_concept: true);
#   - "Ours" is the paper's own network (the appendix's, architecture: paper, no input
#     channel beyond its eight), trained in this configuration (train_paper_written.yaml);
#   - curio's network, trained in the same configuration, is a row of its own ("curio net").
# Companions: ablation_wo_v_paper.yaml (Ours w/o V), ours_partial_paper.yaml,
# real_clevr_paper.yaml; paper_net_seeds_written.yaml (the three seeds of Ours).
#   curio-run experiments/table1_paper.yaml
#   scripts/analysis/paper_diff.py results/table1_paper results/ablation_wo_v_paper
schema_version: 1
extends: table1.yaml
experiment: table1_paper
protocol: {folds: 12, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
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
