# expect: door_listed_twice.yaml:6:5: duplicate door between 'hallway' and 'kitchen' (first on line 5); doors go both ways, so list each one once
# schema: rejects
rooms: [hallway, kitchen]
doors:
  - [hallway, kitchen]
  - [hallway, kitchen]
dusty: [kitchen]
