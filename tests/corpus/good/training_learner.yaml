rooms: [a, b]
doors: [[a, b]]
dusty: [b]
training:
  learner: double-q
