# expect: tab_after_a_dash.yaml:4:4: a tab is used here, where YAML allows only spaces; replace the tab with spaces
# schema: rejects
rooms:
  -	hallway
doors: []
dusty: [hallway]
