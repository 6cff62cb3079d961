# An apartment imported from a robot's map: 'map' names it, relative to this file.
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
map: flat.json
