# expect: positions_unknown_room.yaml:9:3: unknown room 'attic' in 'positions'; the rooms are 'hallway', 'kitchen', 'bedroom'
# beyond-schema: a schema cannot see that a name is not one of the rooms
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions:
  hallway: [0, 0]
  kitchen: [1, 0]
  attic: [0, 1]
