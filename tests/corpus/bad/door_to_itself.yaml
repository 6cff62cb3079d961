# expect: door_to_itself.yaml:4:9: door from 'kitchen' to itself; remove it (with stay: true the robot may stay in a dusty room)
# schema: rejects
rooms: [hallway, kitchen]
doors: [[kitchen, kitchen]]
dusty: [kitchen]
