# experiments/real_clevr_paper_regime.yaml: real CLEVR renders in the paper's regime
# (cnn_features, the policy trained with it on curio's Standard renders). Import the
# renders as real_clevr.yaml says, then:
#   curio-run experiments/real_clevr_paper_regime.yaml [--set datasets.real_clevr.path=DIR]
schema_version: 1
extends: real_clevr.yaml
experiment: real_clevr_paper_regime
vision: {type: cnn_features, params: {model: models/cnn_w96.onnx}}
policies:
  - {label: Random, type: random}
  - {label: Entropy, type: entropy}
  - {label: Entropy+Context, type: entropy_context}
  - {label: Entropy (skip_refused), type: entropy, params: {skip_refused: true}}
  - {label: Entropy+Context (skip_refused), type: entropy_context, params: {skip_refused: true}}
  - {label: Belief greedy, type: belief_greedy}
  - label: Ours
    type: learned
    params: {checkpoint: checkpoints/paper_regime/paper.ckpt, architecture: paper, spatial_inputs: false}
  - {label: curio net, type: learned, params: {checkpoint: checkpoints/paper_regime/learned.ckpt}}
