# SPDX-License-Identifier: MIT
# The Python policy tests (tests/python): the C++ Entropy baseline beside its Python port
# (examples/python/entropy.py), plain and with skip_refused and question_vision, on 2 folds
# of 4 small renders with a visual system that learns from the first image on and a low f_v
# threshold, so that entries come from f_v as well as from answers and beliefs differ. The
# tests point datasets.tiny.path and output_dir at temporary directories.
schema_version: 1
experiment: python_tiny
seed: 7
datasets:
  tiny: {generate: {split: standard, subset: test, count: 8, width: 120, height: 80}}
evaluate: [tiny]
protocol: {folds: 2, images_per_fold: 4, rounds: 8, recall_at: [1, 8], threshold_floor: 0.3}
vision_training: {min_labels_per_state: 1}
vision: {type: clevr_features}
oracle: {type: clevr}
policies:
  - {label: Entropy, type: entropy}
  - {label: EntropyPy, type: python,
     params: {file: ../../../examples/python/entropy.py, class: Entropy}}
  - {label: EntropyAll, type: entropy,
     params: {reference_rate: 0.7, skip_refused: true, question_vision: true}}
  - {label: EntropyAllPy, type: python,
     params: {file: ../../../examples/python/entropy.py, class: Entropy, reference_rate: 0.7,
              skip_refused: true, question_vision: true}}
