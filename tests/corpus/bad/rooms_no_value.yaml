# expect: rooms_no_value.yaml:3:7: 'rooms' must be a list, like rooms: [hallway, kitchen], not empty
# schema: rejects
rooms:
doors: []
dusty: [hallway]
