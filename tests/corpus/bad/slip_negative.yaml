# expect: slip_negative.yaml:6:7: 'slip' must be a probability in [0, 1) (0: the floor never slips), not -0.1
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: -0.1
