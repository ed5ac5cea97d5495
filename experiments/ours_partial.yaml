# experiments/ours_partial.yaml: "Ours-Partial" (paper section 5.2, Fig. 4): on the Mixed test
# set, every fold starts with a visual system already trained on the true labels of the
# Standard train split - it knows the Standard shapes and colours, not Mixed's new ones
# (cuboid, bowl, cone; pink, brown, cyan, orange), which it must learn by asking. Compare
# with the Mixed rows of table1.yaml, whose folds start from a random visual system.
schema_version: 1
extends: table1.yaml
experiment: ours_partial
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  mixed: {generate: {split: mixed, subset: test}}
evaluate: [mixed]
# 300 steps at 3e-4, the best cell of experiments/sweeps/pretrain_steps_val.yaml and
# pretrain_lr_val.yaml on Mixed *validation* (docs/history.md): pre-training that fits
# Standard's vocabulary harder leaves the visual system slower to learn Mixed's.
vision_pretraining: {dataset: standard_train, steps: 300, learning_rate: 3.0e-4}
policies:
  - label: Ours-Partial
    type: learned
    params: {checkpoint: checkpoints/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net (partial), type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
  - {label: Entropy+Context (partial), type: entropy_context}
  - {label: "Entropy+Context (partial, skip_refused)", type: entropy_context,
     params: {skip_refused: true}}
  - {label: Random (partial), type: random}
