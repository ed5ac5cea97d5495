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
# 100 steps at 1e-3, chosen on Mixed *validation* by experiments/sweeps/pretrain_steps_val.yaml
# and pretrain_lr_val.yaml (docs/results.md): longer pre-training fits Standard's vocabulary
# harder and leaves the visual system slower to learn Mixed's.
pretrain: {dataset: standard_train, steps: 100, learning_rate: 1.0e-3}
policies:
  - {label: Ours-Partial, type: learned, params: {checkpoint: checkpoints/learned.ckpt}}
  - {label: Entropy+Context (partial), type: entropy_context}
  - {label: Random (partial), type: random}
