# The map with the import's settings, as 'dusty import' writes it.
rooms: [r1c1, r1c2]
doors: [[r1c1, r1c2]]
dusty: [r1c2]
positions: {r1c1: [0, 0], r1c2: [1, 0]}
map:
  file: ../maps/plan.png
  mode: cells
  cells: 0.25
  resolution: 0.02
