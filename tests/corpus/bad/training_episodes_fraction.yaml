# expect: training_episodes_fraction.yaml:7:13: in 'training': episodes must be a whole number of at least 1, not 2.5
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  episodes: 2.5
