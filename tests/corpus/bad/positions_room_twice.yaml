# expect: positions_room_twice.yaml:8:3: 'hallway' has two positions (first on line 7); give it one
# beyond-schema: a schema cannot see that two spellings name one room
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  HALLWAY: [1, 0]
  kitchen: [1, 0]
  bedroom: [0, 1]
