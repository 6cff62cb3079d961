# expect: room_name_a_list.yaml:3:18: a room name must be plain text, not a list
# schema: rejects
rooms: [hallway, [kitchen]]
doors: []
dusty: [hallway]
