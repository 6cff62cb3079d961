# yaml-language-server: $schema=../schema/apartment.schema.json
# The article's first test apartment: five rooms, dust in the living room,
# and the robot may stay in the living room (R[living room][living room] = 1).
name: Five-room test apartment
rooms: [hallway, bathroom, bedroom, kitchen, living room]
doors:
  - [hallway, bathroom]
  - [hallway, bedroom]
  - [hallway, living room]
  - [bedroom, living room]
  - [kitchen, living room]
dusty: [living room]
stay: true
# Where each room is drawn by 'dusty draw' (x to the right, y downward): rooms with a door are neighbours.
positions:
  bathroom: [0, 0]
  hallway: [1, 0]
  bedroom: [2, 0]
  kitchen: [0, 1]
  living room: [1, 1]
training:
  alpha: 0.8
  gamma: 0.95
  episodes: 1000
  max_steps: 100
  seed: 0
