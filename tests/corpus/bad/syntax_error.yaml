# expect: syntax_error.yaml:4:6: YAML syntax error: did not find expected ',' or ']' (while parsing a flow sequence at 3:8); fix the YAML at that place
# schema: rejects
rooms: [hallway, kitchen
doors: []
dusty: [kitchen]
