# expect: anchor_and_alias.yaml:3:8: the anchor '&rooms' is not supported (dusty reads no anchors or aliases); remove it and write values out in full
# beyond-schema: YAML readers expand the alias before the schema sees the data
rooms: &rooms [hallway, kitchen]
doors: [*rooms]
dusty: [kitchen]
