# experiments/train_paper_written.yaml: the paper's appendix network trained as the paper
# states its setting, for Table 1 as written (table1_paper.yaml). Against
# train_paper_paper_regime.yaml, two settings are read literally:
#   - the visual system's heads start every episode from a random initialisation ("reset to a
#     random initialization"): zero_output_layer: false;
#   - the target's description fills every attribute slot the memory holds, the asked
#     concept's too ("What shape is the <P> <Z> <C> <M> <S>?"): describe_asked_concept: true.
# The features are 128 wide, the width sweeps/cnn_width_written_val.yaml calibrates for these
# settings. The heads' last layers start at zero (output_init: zero: a uniform policy, one-hop with
# p = 1/2, V = 0), chosen on validation by sweeps/train_paper_output_init_written_val.yaml
# against seeds that stall (docs/learned_policy.md, "Seeds that stall").
# 200 episodes of 100 images, as the appendix trains the question generator ("over 200
# episodes"; the paper regime's file runs 400). The policy's own learning rate and gamma
# are not stated (the appendix's "starts from 1e-4 and decreases by a factor 0.99 after each
# image" is the visual system's schedule: read for the policy, updated once per episode, it
# would be 1e-4 x 0.99^100 after the first episode); they are train_paper_paper_regime.yaml's,
# chosen on validation there. Three seeds:
#   curio-train experiments/train_paper_written.yaml
#   curio-train experiments/train_paper_written.yaml --set seed=2019 \
#     --set policy_training.checkpoint=checkpoints/paper_written/paper_seed2019.ckpt
#   (and seed=2020, paper_seed2020.ckpt)
schema_version: 1
experiment: train_paper_written
seed: 2018
datasets:
  standard_train: {generate: {split: standard, subset: train}}
  standard_val: {generate: {split: standard, subset: val}}
evaluate: [standard_val]
protocol: {folds: 2, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision_training: {steps: 50, learning_rate: 1.0e-4, lr_decay: 0.99, min_labels_per_state: 5}
vision: {type: cnn_features, params: {model: models/cnn_w128.onnx, zero_output_layer: false}}
oracle: {type: clevr}
policies:
  - label: Ours
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false,
             learning_rate: 1.0e-2, gamma: 0.5, output_init: zero}
policy_training:
  policy: Ours
  dataset: standard_train
  episodes: 200
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_written/paper.ckpt
