# Words YAML 1.1 reads as booleans or numbers stay the names written.
name: 12
rooms: [no, on, 12, 1.5, Attic]
doors:
  - [no, on]
  - [on, 12]
  - [12, 1.5]
  - [1.5, Attic]
dusty: [Attic]
