# expect: slip_room_too_big.yaml:6:17: 'slip' of 'kitchen' must be a probability in [0, 1) (0: the floor never slips), not 1.5
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: {kitchen: 1.5}
