# Every training setting at an edge of its range.
rooms: [a, b]
doors: [[a, b]]
dusty: [b]
training:
  alpha: 1
  gamma: 0
  episodes: 1
  max_steps: 1
  seed: 0
