# 'dusty' may be a single name instead of a list.
name: Galley flat
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: kitchen
