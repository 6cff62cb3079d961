# expect: merge_key.yaml:6:1: '<<' (a YAML merge key) is not supported; write the keys out in full
# beyond-schema: YAML 1.1 readers merge the keys before the schema sees the data
rooms: [hallway, kitchen]
doors: [[hallway, kitchen]]
dusty: [kitchen]
<<: {stay: true}
