# experiments/sweeps/train_reward_val.yaml: the training sweep that chooses the learned
# policy's reward unit (entries: S_t - S_{t-1} times K x |A|; recall: S_t - S_{t-1}),
# on the Standard *validation* split: train_learned.yaml's training (200 episodes,
# validated on 4 folds of 50 Standard val images) once per value, compared by the
# validation R@50 that picks each checkpoint. About 9 minutes per value on 2 cores.
#   curio-train experiments/sweeps/train_reward_val.yaml
# writes results/train_reward_val/sweep.md and one checkpoint per value beside it.
schema_version: 1
extends: ../train_learned.yaml
experiment: train_reward_val
sweep: {key: policies.0.params.reward, values: [entries, recall]}
