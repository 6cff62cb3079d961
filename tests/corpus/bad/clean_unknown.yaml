# expect: clean_unknown.yaml:6:8: 'clean' must be first or all, not 'every'
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
clean: every
