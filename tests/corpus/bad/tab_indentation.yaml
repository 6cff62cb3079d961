# expect: tab_indentation.yaml:4:1: a tab is used for indentation; YAML allows spaces only, so replace the tab with spaces
# schema: rejects
rooms:
	- hallway
doors: []
dusty: [hallway]
