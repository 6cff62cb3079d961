# expect: grid_with_rooms.yaml:4:1: 'grid' and 'rooms' cannot both be given; a grid's cells are its rooms, so remove one of them
# schema: rejects
rooms: [a]
grid: |
  ..D
