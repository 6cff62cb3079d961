# expect: training_alpha_too_big.yaml:7:10: in 'training': alpha must be a number in (0, 1], not 1.5
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  alpha: 1.5
