# expect: room_name_blank.yaml:3:18: a room name is empty; give it a name
# schema: rejects
rooms: [hallway, '   ']
doors: []
dusty: [hallway]
