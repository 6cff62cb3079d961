# expect: training_no_value.yaml:7:8: in 'training': seed has no value; give a whole number of at least 0 or remove the line
# schema: rejects
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
training:
  seed:
