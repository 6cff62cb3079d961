# expect: room_name_missing.yaml:5:4: a room name is empty; give it a name
# schema: rejects
rooms:
  - hallway
  -
doors: []
dusty: [hallway]
