# expect: unknown_key.yaml:4:1: unknown key 'door' in the apartment file; did you mean 'doors'? (the keys are 'name', 'rooms', 'doors', 'dusty', 'stay', 'clean', 'slip', 'training', 'positions', 'grid', 'map')
# schema: rejects
rooms: [hallway, kitchen]
door: [[hallway, kitchen]]
dusty: [kitchen]
