# expect: training_episodes_one_point_zero.yaml:7:13: in 'training': episodes must be a whole number of at least 1, not 1.0
# beyond-schema: JSON Schema counts 1.0 as an integer; dusty wants a whole number written as one
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  episodes: 1.0
