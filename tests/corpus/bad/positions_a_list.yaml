# expect: positions_a_list.yaml:6:12: 'positions' must be a mapping of rooms to [x, y], like positions: {hallway: [0, 0]}, not a list
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
positions: [[0, 0], [1, 0], [0, 1]]
