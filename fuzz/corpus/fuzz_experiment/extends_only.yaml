extends: table1.yaml
experiment: child
protocol: {folds: 2, images_per_fold: 2, rounds: 3, recall_at: [1]}
