# expect: stay_not_a_bool.yaml:6:7: 'stay' must be true or false, not '2'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
stay: 2
