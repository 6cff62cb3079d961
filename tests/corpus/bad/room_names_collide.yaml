# expect: room_names_collide.yaml:3:31: room 'living_room' is the same name as 'Living room' (line 3) once case, spaces, '-' and '_' are ignored; give each room its own name
# beyond-schema: names are compared without case, spaces, '-' and '_'; uniqueItems compares them exactly
rooms: [Living room, hallway, living_room]
doors: []
dusty: [hallway]
