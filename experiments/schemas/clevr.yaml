# Real CLEVR v1.0: CLEVR's metadata vocabulary, in its metadata order.
schema_version: 1
name: clevr
noun: shape
concepts:
  - {name: size, states: [small, large]}
  - {name: color, states: [gray, red, blue, green, brown, purple, cyan, yellow]}
  - {name: material, states: [rubber, metal]}
  - {name: shape, states: [cube, sphere, cylinder]}
