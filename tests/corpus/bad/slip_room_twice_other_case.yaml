# expect: slip_room_twice_other_case.yaml:6:22: 'kitchen' is listed twice under 'slip' (first on line 6); list it once
# beyond-schema: a schema cannot see that Kitchen and kitchen are one room
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: {Kitchen: 0.2, kitchen: 0.1}
