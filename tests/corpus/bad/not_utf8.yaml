# expect: not_utf8.yaml:3:19: the file is not UTF-8 text (the byte 0xfc here); save it as UTF-8
# schema: rejects
rooms: [hallway, küche]
doors: []
dusty: [hallway]
