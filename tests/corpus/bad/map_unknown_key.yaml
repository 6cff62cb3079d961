# expect: map_unknown_key.yaml:8:3: unknown key 'colour' in 'map'; the keys are 'file', 'mode', 'door_width', 'cells', 'resolution'
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
map:
  file: flat.json
  colour: red
