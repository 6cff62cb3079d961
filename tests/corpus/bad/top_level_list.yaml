# expect: top_level_list.yaml:3:1: the apartment file must be a mapping of keys to values, not a list
# schema: rejects
- hallway
- kitchen
