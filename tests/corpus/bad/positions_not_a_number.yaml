# expect: positions_not_a_number.yaml:8:16: the position of 'kitchen' must be two finite numbers [x, y]; 'east' is not one
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [1, east]
  bedroom: [0, 1]
