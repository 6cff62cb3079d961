# expect: slip_not_a_number.yaml:6:7: 'slip' must be a probability in [0, 1) (0: the floor never slips), not 'x'
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: x
