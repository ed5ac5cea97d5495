# A sweep for the end-to-end tests: tiny.yaml's protocol on a validation subset, once per
# value of Entropy+Context's min_context (results in <output_dir>/sweep_tiny/<run>/).
schema_version: 1
extends: tiny.yaml
experiment: sweep_tiny
datasets:
  tiny: {generate: {split: standard, subset: val, count: 6, width: 120, height: 80}}
sweep: {key: policies.1.params.min_context, values: [0.2, 0.9], metric: R@5}
