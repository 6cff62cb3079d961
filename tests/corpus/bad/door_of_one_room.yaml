# expect: door_of_one_room.yaml:4:9: a door must be a pair of two room names, like [hallway, kitchen]; this one has 1 item
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway]]
dusty: [kitchen]
