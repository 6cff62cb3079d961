# Every room with a position, loosely named, integers and decimals mixed.
rooms: [hallway, Living Room, kitchen]
doors: [[hallway, living room], [living_room, kitchen]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  living-room: [1.5, 0]
  KITCHEN: [1.5, -2.25]
