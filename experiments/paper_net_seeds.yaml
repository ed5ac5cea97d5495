# experiments/paper_net_seeds.yaml: the paper's network in today's regime (clevr_features),
# trained at three seeds (train_paper.yaml at its validation-chosen learning rate and gamma;
# --set seed=S --set experiment=train_paper_seedS --set policy_training.checkpoint=checkpoints/paper_seedS.ckpt),
# each evaluated on Table 1's test sets beside Entropy+Context, so that its lead is reported
# as mean ± sd over training seeds (docs/results.md, "A fair trial of the paper's network").
# Seed 2018's checkpoint is paper.ckpt, Table 1's "Ours" row.
#   curio-run experiments/paper_net_seeds.yaml
schema_version: 1
extends: table1.yaml
experiment: paper_net_seeds
policies:
  - {label: Entropy+Context, type: entropy_context}
  - label: Ours (seed 2018)
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - label: Ours (seed 2019)
    type: learned
    params: {checkpoint: checkpoints/paper_seed2019.ckpt, architecture: paper,
             spatial_inputs: false}
  - label: Ours (seed 2020)
    type: learned
    params: {checkpoint: checkpoints/paper_seed2020.ckpt, architecture: paper,
             spatial_inputs: false}
