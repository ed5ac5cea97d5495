# The paper's Standard split: 3 shapes, 6 colours, 2 materials, 2 sizes.
# Concepts are listed in the order questions speak them; the noun comes last.
schema_version: 1
name: standard
noun: shape
concepts:
  - {name: size, states: [large, small]}
  - {name: color, states: [gray, red, blue, green, yellow, purple]}
  - {name: material, states: [rubber, metal]}
  - {name: shape, states: [cube, sphere, cylinder]}
