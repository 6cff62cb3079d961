# expect: stay_quoted.yaml:6:7: 'stay' must be true or false, not the quoted text 'true'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
stay: 'true'
