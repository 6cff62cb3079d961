# Doors and dust may spell a room with other case, spaces, '-' and '_'.
rooms: [Living room, Hall, Children's room]
doors:
  - [living_room, HALL]
  - [living-room, children's ROOM]
dusty: [CHILDREN'S_ROOM]
