# expect: dusty_listed_twice.yaml:5:18: 'kitchen' is listed twice under 'dusty' (first on line 5); list it once
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen, kitchen]
