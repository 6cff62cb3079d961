# expect: grid_ragged.yaml:5:5: row 2 of 'grid' has 2 cells and row 1 has 4; give every row the same number of characters ('#' for a wall)
# beyond-schema: a pattern cannot compare the lengths of rows
grid: |
  ...D
  ..
