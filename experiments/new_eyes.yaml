# experiments/new_eyes.yaml: the question policies - the learned one trained with
# clevr_features - asking through another visual system, arid_features (generic colour and
# shape features of the box, the kind used for ARID's photos), on Table 1's rendered test
# sets. The paper's claim: the policy is agnostic to the visual system it serves.
schema_version: 1
extends: table1.yaml
experiment: new_eyes
vision: {type: arid_features}
