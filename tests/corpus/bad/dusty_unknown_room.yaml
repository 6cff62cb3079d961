# expect: dusty_unknown_room.yaml:5:9: unknown room 'kitchn' in 'dusty'; did you mean 'kitchen'? (the rooms are 'hallway', 'kitchen')
# beyond-schema: a schema cannot require the dusty names to be among the values listed under 'rooms'
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchn]
