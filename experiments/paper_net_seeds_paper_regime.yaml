# experiments/paper_net_seeds_paper_regime.yaml: the paper's network in the paper's regime,
# trained at three seeds (train_paper_paper_regime.yaml at its validation-chosen learning
# rate and gamma; --set seed=S --set policy_training.checkpoint=checkpoints/paper_regime/paper_seedS.ckpt),
# each evaluated on Table 1's test sets beside Entropy+Context, so that its lead is reported
# as mean ± sd over training seeds (docs/results.md, "A fair trial of the paper's network").
#   curio-run experiments/paper_net_seeds_paper_regime.yaml
schema_version: 1
extends: table1.yaml
experiment: paper_net_seeds_paper_regime
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policies:
  - {label: Entropy+Context, type: entropy_context}
  - label: Ours (seed 2018)
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours (seed 2019)
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper_seed2019.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours (seed 2020)
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper_seed2020.ckpt, architecture: paper,
             spatial_inputs: false}
