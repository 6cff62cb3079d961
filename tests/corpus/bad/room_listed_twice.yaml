# expect: room_listed_twice.yaml:3:27: room 'hallway' is listed twice (first on line 3); list each room once
# schema: rejects
rooms: [hallway, kitchen, hallway]
doors: []
dusty: [kitchen]
