# expect: name_empty.yaml:3:7: 'name' is empty; give it a name
# schema: rejects
name: ''
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
