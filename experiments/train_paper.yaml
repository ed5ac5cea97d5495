# experiments/train_paper.yaml: trains the paper's own policy network (architecture: paper,
# the appendix's "Question Generator" exactly: LSTM K x 32 -> K x 64, GCNs
# z' = relu(sum_j alpha_ij W z_j), reference rows (K-1) x 128, the paper's 8 input channels)
# with everything else as train_learned.yaml: the A2C loss, epsilon 0.1 and validation on the
# Standard val split. Its learning rate and gamma are its own, chosen on validation by
# sweeps/train_paper_lr_val.yaml (1e-2) and sweeps/train_paper_gamma_val.yaml (0.5), and it
# trains the paper's episodes of 100 images, 400 of them (docs/results.md, "A fair trial of
# the paper's network in today's regime"). The best policy goes to checkpoints/paper.ckpt.
#   curio-train experiments/train_paper.yaml [--set seed=S --set experiment=train_paper_seedS
#                                             --set policy_training.checkpoint=checkpoints/paper_seedS.ckpt]
#   curio-train experiments/train_paper.yaml --resume
# The paper's "Adam for the whole model, learning rate 1e-4 decreasing by 0.99 after each
# image" is read as the visual system's schedule (it is the part updated after each image;
# vision_training.learning_rate / lr_decay). The other reading, the policy's Adam at 1e-4 too, is
# one key away: --set policies.0.params.learning_rate=1e-4.
extends: train_learned.yaml
experiment: train_paper
policies:
  - label: Ours (paper net)
    type: learned
    params: {random_init: true, architecture: paper, spatial_inputs: false,
             learning_rate: 1.0e-2, gamma: 0.5}
policy_training:  # the paper's episodes of 100 images (extends: replaces a top-level section whole)
  policy: Ours (paper net)
  dataset: standard_train
  episodes: 400
  images_per_episode: 100
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/paper.ckpt
