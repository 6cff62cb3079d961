# expect: training_not_a_mapping.yaml:6:11: 'training' must be a mapping of keys to values, not 'fast'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training: fast
