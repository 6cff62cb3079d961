rooms: [Hallway, Living room, kitchen]
doors: [[Hallway, Living room], [Hallway, kitchen]]
dusty: [kitchen]
slip:
  living_room: 0.3
  hallway: 0
