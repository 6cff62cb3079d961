# expect: training_alpha_zero.yaml:7:10: in 'training': alpha must be a number in (0, 1], not 0
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  alpha: 0
