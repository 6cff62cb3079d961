# expect: door_listed_twice_reversed.yaml:6:5: duplicate door between 'kitchen' and 'hallway' (first on line 5); doors go both ways, so list each one once
# beyond-schema: [a, b] and [b, a] are different lists to a schema, the same door to dusty
rooms: [hallway, kitchen]
doors:
  - [hallway, kitchen]
  - [kitchen, hallway]
dusty: [kitchen]
