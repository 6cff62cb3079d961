# A grid plan as a text map: rooms r1c1 ... r3c5 (walls '#' are no room), dust in the 'D' cells and r3c1.
name: Grid with walls
grid: |
  ..#.D
  .#...
  ...#.
dusty: [r3c1]
slip: {r2c3: 0.25}
