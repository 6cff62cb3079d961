# expect: positions_same_point.yaml:8:12: 'kitchen' is on the same point as 'hallway' (line 7); give each room its own position
# beyond-schema: a schema checks each value alone, so it cannot compare two rooms' points
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [0.0, 0]
  bedroom: [0, 1]
