# expect: dusty_listed_twice_other_case.yaml:5:18: 'kitchen' is listed twice under 'dusty' (first on line 5); list it once
# beyond-schema: the two names are the same room only once case is ignored
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen, Kitchen]
