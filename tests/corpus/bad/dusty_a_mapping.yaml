# expect: dusty_a_mapping.yaml:5:8: 'dusty' must be a list, like dusty: [kitchen], not a mapping
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: {kitchen: 1}
