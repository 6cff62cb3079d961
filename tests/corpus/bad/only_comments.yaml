# expect: only_comments.yaml: the file holds only comments; an apartment needs rooms, doors and dusty
# schema: rejects
