# experiments/train_correcting.yaml: trains the learned policy to correct its own visual
# beliefs (docs/semantics.md, "Belief correction"). Everything is train_learned.yaml's
# except three keys:
#   - mask: answered: an entry the visual system set one-hot stays a possible target, so
#     the policy may question it (only answered entries are masked);
#   - source_input: true: a slot channel says which entries came from the visual system;
#   - protocol.dialog_end: all_confirmed: a dialog goes on until the Oracle has answered
#     for every entry (or the budget T is spent), so checking a belief is worth a round.
# A wrong belief that is questioned is overwritten by the answer (f_o), and the graph-recall
# reward pays for the fix. The best policy on Standard val goes to checkpoints/correcting.ckpt;
# experiments/sweeps/belief_correction_val.yaml compares it with Ours on validation.
#   curio-train experiments/train_correcting.yaml
schema_version: 1
extends: train_learned.yaml
experiment: train_correcting
protocol: {folds: 2, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           dialog_end: all_confirmed}
policies:
  - label: Ours (correcting)
    type: learned
    params: {random_init: true, mask: answered, source_input: true}
policy_training:  # as train_learned.yaml's (extends: replaces a top-level section whole)
  policy: Ours (correcting)
  dataset: standard_train
  episodes: 200
  images_per_episode: 50
  validation_dataset: standard_val
  validate_every: 10
  validation_folds: 4
  validation_images_per_fold: 50
  checkpoint: checkpoints/correcting.ckpt
