# expect: room_name_dashes.yaml:3:18: room name '-_-' is nothing but '-', '_' and spaces; give it a real name
# schema: rejects
rooms: [hallway, '-_-']
doors: []
dusty: [hallway]
