# expect: training_seed_quoted.yaml:7:9: in 'training': seed must be a whole number of at least 0, not the quoted text '3'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  seed: '3'
