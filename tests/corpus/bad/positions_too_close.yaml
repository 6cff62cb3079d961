# expect: positions_too_close.yaml:8:12: 'kitchen' is 4.94e-324 from 'hallway' (line 7), closer than a millionth of the plan's size (1); move them apart or remove 'positions'
# beyond-schema: a schema checks each value alone, so it cannot compare two rooms' points
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [5.0e-324, 0]
  bedroom: [0, 1]
