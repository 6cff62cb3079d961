# expect: clean_too_many_dusty.yaml:19:8: 'clean: all' takes at most 12 dusty rooms and this apartment has 13 (114,688 states, 212,992 moves); mark fewer rooms dusty or use 'clean: first'
# beyond-schema: the schema does not count the dusty rooms (a grid has them in its text) against the clean rule
rooms: [r0, r1, r2, r3, r4, r5, r6, r7, r8, r9, r10, r11, r12, r13]
doors:
  - [r0, r1]
  - [r0, r2]
  - [r0, r3]
  - [r0, r4]
  - [r0, r5]
  - [r0, r6]
  - [r0, r7]
  - [r0, r8]
  - [r0, r9]
  - [r0, r10]
  - [r0, r11]
  - [r0, r12]
  - [r0, r13]
dusty: [r1, r2, r3, r4, r5, r6, r7, r8, r9, r10, r11, r12, r13]
clean: all
