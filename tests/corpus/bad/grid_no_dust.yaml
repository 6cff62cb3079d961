# expect: grid_no_dust.yaml:3:7: 'grid' marks no dusty room; mark at least one cell 'D' (or list rooms under 'dusty')
# beyond-schema: whether some cell is 'D' or 'dusty' is given is a combination of two keys
grid: |
  ...
