# Accepted, with warnings: 'shed' has no door; from 'attic' and 'loft' no dust can be reached.
rooms: [hall, kitchen, attic, loft, shed]
doors: [[hall, kitchen], [attic, loft]]
dusty: [kitchen]
