# ARID as annotated in the paper's appendix (object, colour, material). The appendix lists
# these 47 object categories (its text says 51); state names are single words.
schema_version: 1
name: arid
noun: object
concepts:
  - {name: color, states: [blue, brown, purple, grey, yellow, mixed, pink, green, orange, black,
                           white, silver, red]}
  - {name: material, states: [cloth, food, metal, plastic, glass, paper]}
  - {name: object, states: [lightbulb, apple, bell, calculator, sponge, keyboard, marker,
                            scissors, glue, lime, flashlight, cell, lemon, instant, peach,
                            toothpaste, bowl, rubber, camera, orange, banana, plate, coffee,
                            ball, mushroom, food, pear, pitcher, dry, kleenex, toothbrush,
                            binder, notebook, garlic, cereal, pliers, comb, tomato, water,
                            stapler, onion, greens, potato, cap, shampoo, hand, soda]}
