# expect: missing_doors.yaml: missing key 'doors'; add the list of doors, like doors: [[hallway, kitchen]] (doors: [] for none)
# schema: rejects
rooms: [hallway, kitchen]
dusty: [kitchen]
