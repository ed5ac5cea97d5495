# experiments/train_paper_self.yaml: the paper network with one change, a self term in every
# graph convolution (self_weight: true, z' = relu(W_s z_i + sum_j alpha_ij W z_j)), trained
# exactly as train_paper.yaml (whose sections it repeats: extends is one level deep). It is the labelled "smallest change" row of
# docs/learned_policy.md: the exact network stalls below Entropy+Context on validation.
#   curio-train experiments/train_paper_self.yaml
extends: train_learned.yaml
experiment: train_paper_self
policies:
  - label: Ours (paper net + self)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false, self_weight: true}
policy_training:
  policy: Ours (paper net + self)
  dataset: standard_train
  episodes: 200
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper_self.ckpt
