# One room, dusty, no door: valid (with a warning that it has no door).
rooms: [studio]
doors: []
dusty: [studio]
