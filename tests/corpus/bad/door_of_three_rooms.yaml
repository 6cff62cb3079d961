# expect: door_of_three_rooms.yaml:4:9: a door must be a pair of two room names, like [hallway, kitchen]; this one has more than two
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen, bedroom]]
dusty: [kitchen]
