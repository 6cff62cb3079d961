# expect: dusty_no_value.yaml:5:7: 'dusty' must be a list, like dusty: [kitchen], not empty
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty:
