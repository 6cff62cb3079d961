rooms: [hallway, kitchen, pantry]
doors: [[hallway, kitchen], [kitchen, pantry]]
dusty: [kitchen, pantry]
stay: true
