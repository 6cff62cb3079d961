# expect: two_documents.yaml:6:1: YAML syntax error: but found another document (expected a single document in the stream at 3:1); fix the YAML at that place
# schema: rejects
rooms: [hallway]
doors: []
dusty: [hallway]
---
rooms: [kitchen]
