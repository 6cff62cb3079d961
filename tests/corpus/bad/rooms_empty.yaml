# expect: rooms_empty.yaml:3:8: 'rooms' is empty; list at least one room
# schema: rejects
rooms: []
doors: []
dusty: [kitchen]
