rooms: [a, b]
doors: [[a, b]]
dusty: [a]
training: {}
