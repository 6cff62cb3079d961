# expect: slip_nan.yaml:6:7: 'slip' must be a probability in [0, 1) (0: the floor never slips), not .nan
# beyond-schema: NaN compares false to every bound, so no JSON Schema range refuses it
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: .nan
