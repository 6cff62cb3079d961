# yaml-language-server: $schema=../schema/apartment.schema.json
# The article's second test apartment: two more rooms, and the dust moved to the
# children's room. The article leaves room 6 unnamed; dusty calls it the study.
name: Seven-room test apartment
rooms: [hallway, bathroom, bedroom, kitchen, living room, children's room, study]
doors:
  - [hallway, bathroom]
  - [hallway, bedroom]
  - [hallway, living room]
  - [bedroom, living room]
  - [bedroom, children's room]
  - [kitchen, living room]
  - [living room, study]
  - [study, children's room]
dusty: [children's room]
stay: false
# Where each room is drawn by 'dusty draw' (x to the right, y downward): rooms with a door are neighbours.
positions:
  bathroom: [0, 0]
  hallway: [1, 0]
  bedroom: [2, 0]
  children's room: [3, 0.5]
  kitchen: [0, 1]
  living room: [1, 1]
  study: [2, 1]
training:
  alpha: 0.8
  gamma: 0.95
  episodes: 1000
  max_steps: 100
  seed: 0
