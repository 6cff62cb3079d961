# expect: training_gamma_one.yaml:7:10: in 'training': gamma must be a number in [0, 1), not 1
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  gamma: 1
