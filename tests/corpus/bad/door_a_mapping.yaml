# expect: door_a_mapping.yaml:5:5: a door must be a pair of two room names, like [hallway, kitchen]; this one is a mapping
# schema: rejects
rooms: [hallway, kitchen]
doors:
  - hallway: kitchen
dusty: [kitchen]
