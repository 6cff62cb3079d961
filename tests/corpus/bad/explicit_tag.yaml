# expect: explicit_tag.yaml:3:9: the YAML tag '!!str' is not allowed (dusty reads plain values only); remove the tag
# beyond-schema: a tag is syntax; the schema sees only the value it gives
rooms: [!!str hallway, kitchen]
doors: []
dusty: [kitchen]
