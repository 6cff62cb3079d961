# expect: two_documents.yaml:6:1: a second YAML document starts here; an apartment file holds one, so remove the '---' line and what follows (or move it to a file of its own)
# schema: rejects
rooms: [hallway]
doors: []
dusty: [hallway]
---
rooms: [kitchen]
