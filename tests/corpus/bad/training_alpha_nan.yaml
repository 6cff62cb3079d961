# expect: training_alpha_nan.yaml:7:10: in 'training': alpha must be a number in (0, 1], not .nan
# beyond-schema: NaN is no JSON value and compares false to every bound, so no range refuses it
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  alpha: .nan
