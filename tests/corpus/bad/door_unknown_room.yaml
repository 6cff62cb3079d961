# expect: door_unknown_room.yaml:4:19: unknown room 'kichen' in a door; did you mean 'kitchen'? (the rooms are 'hallway', 'kitchen')
# beyond-schema: a schema cannot require a door's names to be among the values listed under 'rooms'
rooms: [hallway, kitchen]
doors: [[hallway, kichen]]
dusty: [kitchen]
