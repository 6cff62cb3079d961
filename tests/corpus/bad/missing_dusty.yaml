# expect: missing_dusty.yaml: missing key 'dusty'; add the dusty rooms, like dusty: [kitchen]
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
