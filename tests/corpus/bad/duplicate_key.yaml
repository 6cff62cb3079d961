# expect: duplicate_key.yaml:6:1: duplicate key 'rooms' (first on line 3); keep only one of them
# beyond-schema: YAML readers keep one of the two values, so the schema never sees the duplicate
rooms: [hallway, kitchen]
doors: []
dusty: [kitchen]
rooms: [hallway, kitchen, bedroom]
