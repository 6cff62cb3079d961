# expect: door_not_a_pair.yaml:4:9: a door must be a pair of two room names, like [hallway, kitchen]; this one is 'hallway'
# schema: rejects
rooms: [hallway, kitchen]
doors: [hallway]
dusty: [kitchen]
