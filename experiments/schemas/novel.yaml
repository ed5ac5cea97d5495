# The paper's Novel split: 3 new shapes and 4 new colours; materials and sizes as Standard.
schema_version: 1
name: novel
noun: shape
concepts:
  - {name: size, states: [large, small]}
  - {name: color, states: [pink, brown, cyan, orange]}
  - {name: material, states: [rubber, metal]}
  - {name: shape, states: [cuboid, bowl, cone]}
