# expect: training_decay_unknown.yaml:7:18: in 'training': epsilon_decay must be one of none, linear, exponential, not 'quick'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  epsilon_decay: quick
