# expect: grid_bad_character.yaml:5:5: the character 'o' is not a cell of 'grid'; use '.' for floor, '#' for a wall, 'D' for a dusty room
# schema: rejects
grid: |
  ...D
  ..o.
