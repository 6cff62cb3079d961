# expect: no_dusty_room.yaml:5:8: no dusty room; list at least one room under 'dusty'
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: []
