# expect: positions_too_far.yaml:7:13: the position of 'kitchen' holds 1e308, more than 1e12 from 0; write the positions in a larger unit (any unit will do)
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
positions:
  kitchen: [1e308, 0]
  hallway: [0, 0]
