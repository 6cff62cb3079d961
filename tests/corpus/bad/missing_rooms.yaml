# expect: missing_rooms.yaml: missing key 'rooms'; add the list of rooms, like rooms: [hallway, kitchen]
# schema: rejects
doors: []
dusty: [kitchen]
