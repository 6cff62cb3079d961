# Cleaning every dusty room: the robot learns the shortest tour through them all.
rooms: [hallway, kitchen, bathroom, bedroom]
doors:
  - [hallway, kitchen]
  - [hallway, bathroom]
  - [hallway, bedroom]
dusty: [kitchen, bathroom, bedroom]
clean: all
stay: false
