# expect: positions_not_a_pair.yaml:8:12: the position of 'kitchen' must be [x, y], two numbers, not a list of 3 items
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [1, 0, 2]
  bedroom: [0, 1]
