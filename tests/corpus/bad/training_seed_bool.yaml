# expect: training_seed_bool.yaml:7:9: in 'training': seed must be a whole number of at least 0, not 'true'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  seed: true
