# expect: control_character.yaml:3:21: the control character U+0007 is not allowed in YAML; remove it
# schema: rejects
rooms: [hallway, kitchen]
doors: []
dusty: [hallway]
