# expect: positions_nan.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; '.nan' is not one
# beyond-schema: NaN is no JSON value and compares false to every bound, so no range refuses it
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [1, .nan]
  bedroom: [0, 1]
