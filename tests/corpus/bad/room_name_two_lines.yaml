# expect: room_name_two_lines.yaml:3:18: a room name 'kit\nchen' holds a line break or control character; write it on one line
# schema: rejects
rooms: [hallway, "kit\nchen"]
doors: []
dusty: [hallway]
