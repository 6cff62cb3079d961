# expect: training_seed_negative.yaml:7:9: in 'training': seed must be a whole number of at least 0, not -1
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  seed: -1
