# experiments/ablation_wo_v.yaml: "Ours w/o V" of the paper's Table 1 - the trained policy
# asking with a visual system that never learns (vision_training.enabled false: no bottom-up
# beliefs ever pass the threshold), on Table 1's test sets and protocol.
schema_version: 1
extends: table1.yaml
experiment: ablation_wo_v
vision_training: {enabled: false}
policies:
  - label: Ours w/o V
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net w/o V, type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
