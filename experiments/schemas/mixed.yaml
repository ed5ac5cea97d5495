# The paper's Mixed split: every shape and colour of Standard and Novel.
schema_version: 1
name: mixed
noun: shape
concepts:
  - {name: size, states: [large, small]}
  - {name: color, states: [gray, red, blue, green, yellow, purple, pink, brown, cyan, orange]}
  - {name: material, states: [rubber, metal]}
  - {name: shape, states: [cube, sphere, cylinder, cuboid, bowl, cone]}
