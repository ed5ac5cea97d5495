# experiments/sweeps/cnn_width_written_val.yaml: cnn_width_val.yaml again with the settings
# of Table 1 as written (table1_paper.yaml): heads from a random initialisation and the
# target described with every slot the memory holds. As before, Random alone chooses the
# width, on the Standard *validation* split, by its R@10 and R@50 against the paper's 28.3
# and 59.4 (the smallest of the two differences' maximum); 6 folds of 50, T = 50, two seeds.
#   curio-run experiments/sweeps/cnn_width_written_val.yaml
#   scripts/analysis/calibration.py results/cnn_width_written_val
schema_version: 1
extends: cnn_width_val.yaml
experiment: cnn_width_written_val
protocol: {folds: 6, images_per_fold: 50, rounds: 50, recall_at: [10, 20, 50],
           describe_asked_concept: true}
vision: {type: cnn_features, params: {model: ../models/cnn_w16.onnx, zero_output_layer: false}}
