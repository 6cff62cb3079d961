# expect: training_gamma_inf.yaml:7:10: in 'training': gamma must be a number in [0, 1), not .inf
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  gamma: .inf
