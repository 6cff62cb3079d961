# expect: python_tag.yaml:3:8: the YAML tag '!!python/object/apply:os.system' is not allowed (dusty reads plain values only); remove the tag
# schema: rejects
rooms: !!python/object/apply:os.system ['echo pwned']
doors: []
dusty: [kitchen]
