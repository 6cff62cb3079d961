# expect: door_to_itself_other_case.yaml:4:9: door from 'kitchen' to itself; remove it (with stay: true the robot may stay in a dusty room)
# beyond-schema: the two names are the same room only once case is ignored
rooms: [hallway, kitchen]
doors: [[kitchen, Kitchen]]
dusty: [kitchen]
