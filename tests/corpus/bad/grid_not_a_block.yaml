# expect: grid_not_a_block.yaml:3:7: 'grid' must be a block of rows after 'grid: |', one character per cell ('.' for floor, '#' for a wall, 'D' for a dusty room), not '..D'
# beyond-schema: a schema sees the text, not that it was written on one line instead of as a block
grid: ..D
