# expect: slip_unknown_room.yaml:6:8: unknown room 'kitchn' in 'slip'; did you mean 'kitchen'? (the rooms are 'hallway', 'kitchen', 'bedroom')
# beyond-schema: a schema cannot know which rooms the file lists
rooms: [hallway, kitchen, bedroom]
doors: [[hallway, kitchen], [hallway, bedroom]]
dusty: [kitchen]
slip: {kitchn: 0.2}
