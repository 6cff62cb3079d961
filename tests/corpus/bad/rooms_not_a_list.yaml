# expect: rooms_not_a_list.yaml:3:8: 'rooms' must be a list, like rooms: [hallway, kitchen], not 'hallway'
# schema: rejects
rooms: hallway
doors: []
dusty: [hallway]
