# experiments/sweeps/train_paper_output_init_written_val.yaml: how the paper network's heads
# start, in the as-written configuration (train_paper_written.yaml): last layers drawn at
# random like every layer (random), the value heads' at zero (zero_value: V = 0), or every
# head's at zero (zero: also a uniform policy that asks one-hop with p = 1/2). Chosen on the
# Standard *validation* split by the best validation R@50 of each training, at the three
# seeds of the final trainings (the choice is about seeds that stall; the paper regime's
# stalled one is 2020), by the worst seed first, then the mean:
#   for s in 2018 2019 2020; do
#     curio-train experiments/sweeps/train_paper_output_init_written_val.yaml --set seed=$s \
#       --set experiment=train_paper_output_init_written_val_s$s
#   done
# 150 episodes each: the stalls of the paper regime's seeds showed in their first 10
# episodes (one_hop_share from 0.77 to 0.05 and value losses up to 118).
schema_version: 1
extends: ../train_paper_written.yaml
experiment: train_paper_output_init_written_val
vision: {type: cnn_features, params: {model: ../models/cnn_w128.onnx, zero_output_layer: false}}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 150
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: ../checkpoints/paper_written/sweep_output_init.ckpt
sweep: {key: policies.0.params.output_init, values: [zero, zero_value, random]}
