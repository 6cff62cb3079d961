name: "Block style, quoted names"
rooms:
  - "hallway"
  - 'bathroom'
  - bedroom   # a comment after a name
doors:
  -
    - hallway
    - bathroom
  - - hallway
    - bedroom
dusty:
  - bedroom
stay: false
