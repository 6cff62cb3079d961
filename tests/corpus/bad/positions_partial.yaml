# expect: positions_partial.yaml:6:1: 'positions' gives no position for 'bedroom'; list every room or remove 'positions'
# beyond-schema: a schema cannot see that a room listed under 'rooms' has no position
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [1, 0]
