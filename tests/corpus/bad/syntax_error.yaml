# expect: syntax_error.yaml:3:8: the '[' here is never closed; end the list with ']' on this line (or put each item on its own '- ' line)
# schema: rejects
rooms: [hallway, kitchen
doors: []
dusty: [kitchen]
