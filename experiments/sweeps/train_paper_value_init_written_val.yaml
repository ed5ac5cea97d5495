# experiments/sweeps/train_paper_value_init_written_val.yaml: whether the paper network's
# value heads start from random weights or from a zero last layer, in the as-written
# configuration (train_paper_written.yaml), chosen on the Standard *validation* split by the
# best validation R@50 of each training. The choice is about seeds that stall, so the sweep
# runs at the three seeds of the final trainings (the paper regime's stalled one is 2020):
#   for s in 2018 2019 2020; do
#     curio-train experiments/sweeps/train_paper_value_init_written_val.yaml --set seed=$s \
#       --set experiment=train_paper_value_init_written_val_s$s
#   done
# 150 episodes each: the stalls of the paper regime's seeds showed in their first 10
# episodes (one_hop_share from 0.77 to 0.05 and value losses up to 118).
schema_version: 1
extends: ../train_paper_written.yaml
experiment: train_paper_value_init_written_val
vision: {type: cnn_features, params: {model: ../models/cnn_w96.onnx, zero_output_layer: false}}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 150
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: ../checkpoints/paper_written/sweep_value_init.ckpt
sweep: {key: policies.0.params.value_init, values: [random, zero]}
