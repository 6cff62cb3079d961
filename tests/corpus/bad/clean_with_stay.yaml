# expect: clean_with_stay.yaml:7:8: 'clean: all' and 'stay: true' do not go together (a tour ends once all is clean); remove one
# schema: rejects
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
stay: true
clean: all
